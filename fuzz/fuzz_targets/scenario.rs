//! The scenario loader with `--set` on arbitrary text: the bytes up to the first NUL are a
//! scenario file, each later NUL-separated piece one `--set FIELD=VALUE`. A scenario that
//! loads and validates is then built (robot loaded, stability checked) but not run. Any
//! refusal must be one line; nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sim::{Scenario, Simulation};

fn one_line(e: &dyn std::fmt::Display) {
    let line = e.to_string();
    assert!(!line.contains('\n'), "two lines: {line:?}");
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut parts = text.split('\0');
    let file = parts.next().unwrap_or("");
    let mut sc = match Scenario::from_toml_str(file, "fuzz.toml") {
        Ok(sc) => sc,
        Err(e) => return one_line(&e),
    };
    for set in parts {
        if let Err(e) = sc.apply_set(set) {
            return one_line(&e);
        }
    }
    if let Err(e) = sc.validate() {
        return one_line(&e);
    }
    // Keep a run's size sane for the fuzzer: a build preallocates the log.
    if sc.simulation.duration / sc.controller.period > 1e5 {
        return;
    }
    if let Err(e) = Simulation::new(&sc) {
        one_line(&e);
    }
});
