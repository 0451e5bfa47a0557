//! `safetrack gui --help` describes each option on its own (issue 23, defect 8): the text
//! of `--triads` used to describe three options and `--joint-axes` and `--no-ghost` had
//! none; `--full-meshes` says the same bounds as docs/guide/gui-3d-view.md.

use std::process::Command;

#[test]
fn every_view_option_has_its_own_help_line() {
    let out = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(["gui", "--help"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    // The text of each option: its line and the lines after it up to the next option's.
    let text_of = |flag: &str| -> String {
        let lines: Vec<&str> = help.lines().collect();
        let start = lines
            .iter()
            .position(|l| l.trim_start().starts_with(flag))
            .unwrap_or_else(|| panic!("{flag} in {help}"));
        let mut text = lines[start].trim_start()[flag.len()..].to_owned();
        for l in &lines[start + 1..] {
            if l.trim_start().starts_with('-') {
                break;
            }
            text.push(' ');
            text.push_str(l.trim());
        }
        text.split_whitespace().collect::<Vec<_>>().join(" ")
    };
    for (flag, says) in [
        ("--triads", "triad"),
        ("--joint-axes", "axis"),
        ("--no-ghost", "ghost"),
    ] {
        let t = text_of(flag);
        assert!(t.contains(says), "{flag}: {t:?}");
        for other in ["--triads", "--joint-axes", "--no-ghost"] {
            assert!(!t.contains(other), "{flag} describes {other}: {t:?}");
        }
    }
    assert!(!text_of("--triads").contains("ghost"));
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/guide/gui-3d-view.md"),
    )
    .unwrap();
    let full = text_of("--full-meshes");
    assert!(full.contains("0.5 mm"), "{full}");
    assert!(docs.contains("error bound 0.5 mm"));
}
