//! A sweep file on arbitrary text: parsed (`Spec::from_str_at`), its fields checked, its
//! case count, sample, first and last cases and fingerprint found, and the first sampled
//! case checked as a run would check it. Any refusal must be one line; nothing may panic
//! or hang (however many cases the file declares: cases are found from their ids).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use sweep::Spec;

fn one_line(e: &dyn std::fmt::Display) {
    let line = e.to_string();
    assert!(!line.contains('\n'), "two lines: {line:?}");
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // A `scenario` naming a file is read relative to this (missing) folder.
    let spec = match Spec::from_str_at(text, Path::new("fuzz-sweeps/fuzz.toml")) {
        Ok(s) => s,
        Err(e) => return one_line(&e),
    };
    if let Err(e) = spec.check_fields() {
        return one_line(&e);
    }
    let n = spec.case_count();
    assert!(n >= 1 && n <= sweep::spec::MAX_CASES, "{n} cases");
    let ids = spec.sample_ids(None);
    assert!(!ids.is_empty() && ids.iter().all(|&id| id < n));
    for id in [0, n - 1] {
        let case = spec.case(id);
        assert_eq!(case.values.len(), spec.fields().len());
        if let Err(e) = case.scenario(&spec.base) {
            one_line(&e);
        }
    }
    // The fingerprint of a sweep of up to 100 000 cases hashes every case: keep it for
    // the small ones, the fuzzer's time is better spent elsewhere.
    if n <= 1000 || n > sweep::cases::CASE_FINGERPRINT_UP_TO {
        assert_eq!(spec.fingerprint().len(), 16);
    }
    // Keep a check's size sane (a build preallocates the log of its run).
    let sc = &spec.base;
    if sc.simulation.duration / sc.controller.period > 1e5 {
        return;
    }
    if let Err(e) = sweep::cases::Checker::new(&spec).check(ids[0]) {
        one_line(&e);
    }
});
