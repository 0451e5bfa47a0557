//! Every plot kind, of one run and of an overlay, renders a PNG of the expected size with
//! data drawn in it; the approach-speed plot only from logs with the `[pfl]` columns.

use std::collections::HashSet;
use std::fs;
use std::path::Path;

use report::{write_comparison_files, write_run, ComparedRun, Trace};
use sim::{Scenario, Simulation};

fn short_run(set: &[&str]) -> Simulation {
    run_of(Scenario::seed(), set)
}

/// A short run of `scenarios/chest.toml`: the hand meets the chest at 0.79 s with `[pfl]`
/// on.
fn chest_run(set: &[&str]) -> Simulation {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/chest.toml");
    let sc = Scenario::from_file(path).unwrap();
    run_of(sc, &[&["simulation.duration=1.2"], set].concat())
}

fn run_of(mut sc: Scenario, set: &[&str]) -> Simulation {
    sc.apply_set("simulation.duration=2.0").unwrap();
    sc.apply_set("simulation.substeps=1").unwrap();
    for s in set {
        sc.apply_set(s).unwrap();
    }
    let mut sim = Simulation::new(&sc).unwrap();
    sim.run_to_end(|_, _| {}).unwrap();
    sim
}

/// Width, height and RGB pixels of a PNG.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// The PNG has the size wanted, many colours (anti-aliased lines of several hues, text)
/// and, in the middle of it where the data area is, enough ink that something is drawn.
fn check(path: &Path, size: (u32, u32), min_colours: usize) {
    let (w, h, rgb) = decode(path);
    assert_eq!((w, h), size, "{}", path.display());
    let colours: HashSet<[u8; 3]> = rgb.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    assert!(
        colours.len() >= min_colours,
        "{}: {} colours",
        path.display(),
        colours.len()
    );
    // Saturated (not grey) pixels are data lines: grid, axes and text are grey.
    let hued = rgb
        .chunks_exact(3)
        .filter(|p| {
            let (lo, hi) = (p.iter().min().unwrap(), p.iter().max().unwrap());
            hi - lo > 60
        })
        .count();
    assert!(
        hued > (w * h / 400) as usize,
        "{}: {hued} coloured pixels",
        path.display()
    );
    let white = rgb
        .chunks_exact(3)
        .filter(|p| p == &[255, 255, 255])
        .count();
    assert!(white < (w * h) as usize, "{}: blank", path.display());
    assert!(
        white > (w * h / 4) as usize,
        "{}: no background",
        path.display()
    );
}

#[test]
fn every_plot_of_a_run_and_of_an_overlay_is_drawn() {
    let tmp = tempfile::tempdir().unwrap();
    let a = short_run(&[]);
    write_run(tmp.path(), &a).unwrap();
    check(&tmp.path().join("contact_force.png"), (1000, 420), 40);
    check(&tmp.path().join("time_stamp.png"), (1000, 660), 40);
    check(&tmp.path().join("joint_torques.png"), (1000, 420), 60);
    check(&tmp.path().join("joints.png"), (1400, 1320), 60);
    // The seed's log has no `[pfl]` columns.
    assert!(!tmp.path().join("approach_speed.png").exists());
    assert!(!tmp.path().join("approach_speed.svg").exists());

    let b = short_run(&["scaling.enabled=false"]);
    let (ta, tb) = (Trace::from_log(a.log()), Trace::from_log(b.log()));
    let (sa, sb) = (a.summary(), b.summary());
    let runs = [
        ComparedRun {
            label: "a",
            summary: &sa,
            trace: &ta,
        },
        ComparedRun {
            label: "b",
            summary: &sb,
            trace: &tb,
        },
    ];
    write_comparison_files(tmp.path(), "seed", "A and B", &runs, &["a", "b"]).unwrap();
    check(
        &tmp.path().join("compare_contact_force.png"),
        (1000, 420),
        40,
    );
    check(&tmp.path().join("compare_time_stamp.png"), (1000, 660), 40);
    check(
        &tmp.path().join("compare_joint_torques.png"),
        (1400, 1320),
        60,
    );
    for f in [
        "compare_contact_force.svg",
        "compare_time_stamp.svg",
        "compare_joint_torques.svg",
    ] {
        let svg = fs::read_to_string(tmp.path().join(f)).unwrap();
        assert!(svg.contains("<polyline"), "{f}");
    }
    assert!(!tmp.path().join("compare_approach_speed.png").exists());
    let md = fs::read_to_string(tmp.path().join("comparison.md")).unwrap();
    assert!(!md.contains("approach"), "{md}");
}

#[test]
fn the_approach_speed_is_drawn_from_a_log_with_the_pfl_columns() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let on = chest_run(&["pfl.enabled=true"]);
    write_run(&a, &on).unwrap();
    // One panel, the chest's; its lines in the palette's blue, red and orange.
    check(&a.join("approach_speed.png"), (1000, 420), 40);
    let (_, _, rgb) = decode(&a.join("approach_speed.png"));
    for k in [3, 0, 1] {
        let [r, g, b] = report::palette::series_rgb(k);
        let n = rgb.chunks_exact(3).filter(|p| p == &[r, g, b]).count();
        assert!(n > 200, "series colour {k}: {n} pixels");
    }
    let svg = fs::read_to_string(a.join("approach_speed.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("<polyline") && svg.contains("chest"), "{svg}");

    // Overlaid with the same scenario where the chest is an object (no body model, so no
    // approach columns): only the run with the columns.
    let off = chest_run(&["pfl.enabled=false", "obstacles.chest.region=\"object\""]);
    write_run(&b, &off).unwrap();
    assert!(!b.join("approach_speed.png").exists());
    let (ta, tb) = (Trace::from_log(off.log()), Trace::from_log(on.log()));
    let (sa, sb) = (off.summary(), on.summary());
    let runs = [
        ComparedRun {
            label: "off",
            summary: &sa,
            trace: &ta,
        },
        ComparedRun {
            label: "pfl",
            summary: &sb,
            trace: &tb,
        },
    ];
    write_comparison_files(tmp.path(), "chest", "off and pfl", &runs, &["b", "a"]).unwrap();
    check(
        &tmp.path().join("compare_approach_speed.png"),
        (1000, 420),
        40,
    );
    let svg = fs::read_to_string(tmp.path().join("compare_approach_speed.svg")).unwrap();
    assert!(svg.contains("approach, pfl") && !svg.contains("approach, off"));
    let md = fs::read_to_string(tmp.path().join("comparison.md")).unwrap();
    assert!(md.contains("`compare_approach_speed`"), "{md}");
}
