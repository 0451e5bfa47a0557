//! The approach-speed plot through the binary: `run` writes it when the log has the
//! approach columns (any run with a body-region obstacle, `[pfl]` on or off), `compare`
//! overlays the runs that have them, and a run without them (the chest as an object)
//! writes none.

use std::path::Path;
use std::process::{Command, Output};

const CHEST: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/chest.toml");

/// `safetrack ARGS` on the chest, cut to 1.2 s (the touch is at 0.79 s), without a
/// progress bar; it must succeed.
fn on_the_chest(cwd: &Path, args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(args)
        .args(["--scenario", CHEST, "--set", "simulation.duration=1.2"])
        .arg("--quiet")
        .current_dir(cwd)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A PNG's width and height from its header, after checking the signature.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    assert_eq!(&bytes[12..16], b"IHDR", "{}", path.display());
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

fn is_svg(path: &Path) -> bool {
    let text = std::fs::read_to_string(path).unwrap();
    text.starts_with("<svg") && text.trim_end().ends_with("</svg>") && text.contains("<polyline")
}

#[test]
fn run_and_compare_draw_the_approach_speed_only_with_the_pfl_columns() {
    let tmp = tempfile::tempdir().unwrap();
    on_the_chest(
        tmp.path(),
        &["run", "--set", "pfl.enabled=true", "--out", "on"],
    );
    let on = tmp.path().join("on");
    assert_eq!(png_size(&on.join("approach_speed.png")), (1000, 420));
    assert!(is_svg(&on.join("approach_speed.svg")));
    let header = std::fs::read_to_string(on.join("log.csv")).unwrap();
    assert!(header.lines().next().unwrap().contains("pfl_speed_chest"));

    // [pfl] off: the approach is followed (and drawn) all the same.
    on_the_chest(
        tmp.path(),
        &["run", "--set", "pfl.enabled=false", "--out", "off"],
    );
    assert!(tmp.path().join("off/approach_speed.png").is_file());
    // The chest as an object: no body model, no approach, no plot.
    on_the_chest(
        tmp.path(),
        &[
            "run",
            "--set",
            "obstacles.chest.region=\"object\"",
            "--out",
            "object",
        ],
    );
    let object = tmp.path().join("object");
    assert!(object.join("contact_force.png").is_file());
    assert!(!object.join("approach_speed.png").exists());
    assert!(!object.join("approach_speed.svg").exists());

    on_the_chest(
        tmp.path(),
        &["compare", "--strategies", "off,pfl", "--out", "cmp"],
    );
    let cmp = tmp.path().join("cmp");
    assert_eq!(
        png_size(&cmp.join("compare_approach_speed.png")),
        (1000, 420)
    );
    assert!(is_svg(&cmp.join("compare_approach_speed.svg")));
    assert!(cmp.join("pfl/approach_speed.png").is_file());
    assert!(cmp.join("scaling_off/approach_speed.png").is_file());
    let md = std::fs::read_to_string(cmp.join("comparison.md")).unwrap();
    assert!(md.contains("`compare_approach_speed`"), "{md}");
}
