//! Sweep files: deterministic cases and ids, the shards, and one located line per bad file.

use std::path::Path;

use sweep::{Shard, Spec};

fn parse(text: &str) -> Result<Spec, String> {
    Spec::from_str_at(text, Path::new("sweeps/x.toml")).map_err(|e| e.to_string())
}

const GRID: &str = r#"
[axes]
"scaling.tau_stop" = [4.0, 6.0]
"obstacle.point" = [[0.7, 0.0, 0.0], [0.8, 0.0, 0.0], [0.9, 0.0, 0.0]]
"sensors.seed" = { range = [1, 2] }
[random]
n = 3
seed = 11
"plant.payload_mass" = { uniform = [0.1, 0.4] }
"#;

#[test]
fn cases_are_the_product_first_axis_slowest_then_the_draws() {
    let spec = parse(GRID).unwrap();
    assert_eq!(spec.case_count(), 2 * 3 * 2 * 3);
    let cases = spec.cases();
    assert_eq!(cases.len(), 36);
    for (i, c) in cases.iter().enumerate() {
        assert_eq!(c.id, i as u64);
    }
    // id = ((tau_stop · 3 + point) · 2 + seed) · 3 + draw.
    let c = &cases[((3 + 2) * 2 + 1) * 3 + 2];
    assert_eq!(
        c.sets()[..3],
        [
            "scaling.tau_stop=6.0".to_string(),
            "obstacle.point=[0.9, 0.0, 0.0]".to_string(),
            "sensors.seed=2".to_string(),
        ]
    );
    // The same draw at every grid point, different draws within one, all in range.
    let payload = |id: usize| cases[id].values[3].1.as_float().unwrap();
    for g in 0..12 {
        for d in 0..3 {
            assert_eq!(payload(g * 3 + d), payload(d));
            assert!((0.1..0.4).contains(&payload(g * 3 + d)));
        }
    }
    assert_ne!(payload(0), payload(1));
    assert_ne!(payload(1), payload(2));
}

#[test]
fn the_same_file_gives_the_same_cases_and_fingerprint() {
    let (a, b) = (parse(GRID).unwrap(), parse(GRID).unwrap());
    assert_eq!(a.cases(), b.cases());
    assert_eq!(a.fingerprint(), b.fingerprint());
    // Another seed draws other payloads and is another sweep.
    let c = parse(&GRID.replace("seed = 11", "seed = 12")).unwrap();
    assert_ne!(a.cases()[0].values[3], c.cases()[0].values[3]);
    assert_ne!(a.fingerprint(), c.fingerprint());
    // A comment changes nothing.
    let d = parse(&format!("# a note\n{GRID}")).unwrap();
    assert_eq!(a.fingerprint(), d.fingerprint());
}

#[test]
fn float_steps_include_both_ends() {
    let spec =
        parse("[axes]\n\"scaling.tau_stop\" = { from = 4.0, to = 5.0, steps = 5 }\n").unwrap();
    let v: Vec<f64> = spec.axes[0]
        .values
        .iter()
        .map(|v| v.as_float().unwrap())
        .collect();
    assert_eq!(v, [4.0, 4.25, 4.5, 4.75, 5.0]);
}

#[test]
fn shards_split_the_cases_exactly_once() {
    let spec = parse(GRID).unwrap();
    let n = 5;
    let mut seen = vec![0; spec.case_count() as usize];
    for k in 1..=n {
        let s = Shard::new(k, n).unwrap();
        for id in 0..spec.case_count() {
            if s.holds(id) {
                seen[id as usize] += 1;
            }
        }
    }
    assert!(seen.iter().all(|&c| c == 1));
}

#[test]
fn invalid_combinations_are_found_before_anything_runs() {
    let spec =
        parse("[axes]\n\"scaling.tau_low\" = [2.0, 7.0]\n\"scaling.tau_stop\" = [6.0, 8.0]\n")
            .unwrap();
    let ids: Vec<u64> = (0..spec.case_count()).collect();
    let prepared = spec.prepare(&ids).unwrap();
    // tau_low 7 with tau_stop 6 is the one invalid case (id 2).
    let bad: Vec<usize> = prepared
        .iter()
        .enumerate()
        .filter(|(_, p)| p.is_err())
        .map(|(i, _)| i)
        .collect();
    assert_eq!(bad, [2]);
    let msg = prepared[2].as_ref().unwrap_err();
    assert!(msg.contains("scaling.tau"), "{msg}");
    assert!(!msg.contains('\n'));
}

#[test]
fn one_case_alone_is_its_row_of_the_whole_sweep() {
    // Short runs: 0.3 s each; case 2 (tau_low 7 > tau_stop 6) is invalid.
    let spec = parse(
        "[axes]\n\"simulation.duration\" = [0.3]\n\"scaling.tau_low\" = [2.0, 7.0]\n\"scaling.tau_stop\" = [6.0, 8.0]\n",
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let opts = sweep::Options {
        jobs: Some(2),
        ..Default::default()
    };
    let outcome = sweep::run::run(&spec, dir.path(), &opts, |_, _| {}, |_, _| {}).unwrap();
    assert_eq!((outcome.ok, outcome.invalid), (3, 1));
    let (rows, _) = sweep::table::read_parquet(&outcome.table).unwrap();
    for (id, whole) in rows.iter().enumerate() {
        let mut alone = sweep::run::run_one(&spec, id as u64).unwrap();
        let mut whole = whole.clone();
        // The table has every column in every row (nulls where a row lacks one).
        whole.retain(|k, v| alone.contains_key(k) || *v != sweep::table::Cell::Null);
        for row in [&mut alone, &mut whole] {
            row.remove("wall_time_s");
        }
        assert_eq!(alone, whole, "case {id}");
    }
    let invalid = sweep::run::run_one(&spec, 2).unwrap();
    assert_eq!(invalid["status"], sweep::table::Cell::Str("invalid".into()));
    let e = sweep::run::run_one(&spec, 4).unwrap_err().to_string();
    assert_eq!(e, "sweeps/x.toml: no case 4; the sweep has 4 (0 to 3)");
}

#[test]
fn bad_sweep_files_give_one_located_line_each() {
    let cases: &[(&str, &[&str])] = &[
        ("[axes\n", &["sweeps/x.toml:1"]),
        ("scenario = 3\n", &["sweeps/x.toml:1", "scenario", "string"]),
        ("scenario = \"nowhere.toml\"\n", &["sweeps/x.toml:1", "scenario", "no such scenario file"]),
        ("[axis]\n\"a.b\" = [1]\n", &["sweeps/x.toml:1", "axis", "unknown field"]),
        ("[axes]\n\"scaling.tau_stp\" = [1.0]\n", &["sweeps/x.toml:2", "axes.\"scaling.tau_stp\"[0]", "unknown field"]),
        ("[axes]\n\"scaling.tau_stop\" = [\n  4.0,\n  \"high\",\n]\n", &["sweeps/x.toml:4", "axes.\"scaling.tau_stop\"[1]"]),
        ("[axes]\n\"scaling.tau_stop\" = []\n", &["sweeps/x.toml:2", "no values"]),
        ("[axes]\n\"sensors.seed\" = { range = [5, 1] }\n", &["sweeps/x.toml:2", "range", "below"]),
        ("[axes]\n\"sensors.seed\" = { range = [1.0, 3] }\n", &["sweeps/x.toml:2", "range", "integers"]),
        ("[axes]\n\"scaling.tau_stop\" = { from = 1.0, to = 2.0 }\n", &["sweeps/x.toml:2", "unknown generator"]),
        ("[axes]\n\"scaling.tau_stop\" = { from = 1.0, to = 2.0, steps = 1 }\n", &["sweeps/x.toml:2", "steps", "at least 2"]),
        ("[axes]\n\"scaling.tau_stop\" = 4.0\n", &["sweeps/x.toml:2", "must be a list"]),
        ("[axes]\n\"sensors.seed\" = { range = [1, 100000000] }\n", &["sweeps/x.toml:2", "more than"]),
        ("[axes]\n\"sensors.seed\" = { range = [-9223372036854775808, 9223372036854775807] }\n", &["sweeps/x.toml:2", "18446744073709551616 values", "more than"]),
        ("[random]\nseed = 1\n\"plant.payload_mass\" = { uniform = [0.0, 1.0] }\n", &["sweeps/x.toml:1", "random.n", "missing"]),
        ("[random]\nn = 0\n\"plant.payload_mass\" = { uniform = [0.0, 1.0] }\n", &["sweeps/x.toml:2", "random.n"]),
        ("[random]\nn = 2\n\"plant.payload_mass\" = { uniform = [1.0, 0.0] }\n", &["sweeps/x.toml:3", "uniform"]),
        ("[random]\nn = 2\n\"plant.payload_mass\" = { normal = [1.0, 0.0] }\n", &["sweeps/x.toml:3", "uniform"]),
        ("[random]\nn = 2\n\"plant.payload_mas\" = { uniform = [0.0, 1.0] }\n", &["sweeps/x.toml:3", "random.\"plant.payload_mas\"", "unknown field"]),
        ("[axes]\n\"sensors.seed\" = [1]\n[random]\nn = 2\n\"sensors.seed\" = { uniform = [1, 9] }\n", &["sweeps/x.toml:5", "sensors.seed", "swept twice"]),
        ("[axes]\n\"sensors.seed\" = [1]\n[report]\ntune = [\"scaling.tau_low\"]\n", &["sweeps/x.toml:4", "report.tune", "not an axis"]),
        ("[report]\ncolour = 1\n", &["sweeps/x.toml:2", "report.colour", "unknown field"]),
        ("[axes]\n\"scaling\" = [1.0]\n", &["sweeps/x.toml:2", "is a section"]),
    ];
    for (text, expected) in cases {
        let err = match parse(text) {
            Err(e) => e,
            Ok(spec) => match spec.check_fields() {
                Err(e) => e.to_string(),
                Ok(()) => panic!("accepted: {text:?}"),
            },
        };
        assert!(!err.contains('\n'), "{text:?}: more than one line: {err}");
        for e in *expected {
            assert!(err.contains(e), "{text:?}: {err:?} lacks {e:?}");
        }
    }
}

/// Issue 22: a sweep whose `scenario` is a folder or a FIFO said "no such scenario file";
/// a sweep file that is a FIFO blocked.
#[test]
fn a_scenario_or_sweep_file_that_is_no_regular_file_says_what_it_is() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("folder.toml")).unwrap();
    let at = dir.path().join("x.toml");
    let e = Spec::from_str_at("scenario = \"folder.toml\"\n", &at)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("x.toml:1: scenario: ")
            && e.ends_with("folder.toml: is a directory, not a regular file"),
        "{e}"
    );
    let e = Spec::from_file(dir.path().join("folder.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("folder.toml: the sweep file is a directory, not a regular file"),
        "{e}"
    );
    #[cfg(unix)]
    {
        let fifo = dir.path().join("pipe.toml");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = Spec::from_str_at("scenario = \"pipe.toml\"\n", &at)
                .unwrap_err()
                .to_string();
            assert!(
                e.ends_with("pipe.toml: is a FIFO (named pipe), not a regular file"),
                "{e}"
            );
            let e = Spec::from_file(&fifo).unwrap_err().to_string();
            assert!(e.contains("the sweep file is a FIFO"), "{e}");
        }
    }
}

/// Issue 22: a sweep of ten million cases spent minutes enumerating and checking every
/// case before the first ran. Its cases are now found from their ids (an axis keeps its
/// rule, not its values), a sample is checked, and the fingerprint is of the definition.
#[test]
fn a_sweep_of_ten_million_cases_is_enumerated_from_the_ids() {
    let text =
        "[axes]\n\"scaling.tau_stop\" = [4.0, 6.0]\n\"sensors.seed\" = { range = [1, 5000000] }\n";
    let spec = parse(text).unwrap();
    assert_eq!(spec.case_count(), 10_000_000);
    let last = spec.case(9_999_999);
    assert_eq!(
        last.sets(),
        ["scaling.tau_stop=6.0", "sensors.seed=5000000"]
    );
    assert_eq!(spec.case(5_000_000).sets()[1], "sensors.seed=1");
    // The sample: first, last and some between, sorted, each once; in a shard, its own.
    let ids = spec.sample_ids(None);
    assert_eq!((ids[0], *ids.last().unwrap()), (0, 9_999_999));
    assert!(ids.len() >= 8 && ids.len() <= 16, "{ids:?}");
    assert!(ids.windows(2).all(|w| w[0] < w[1]));
    let shard = Shard::new(3, 7).unwrap();
    let in_shard = spec.sample_ids(Some(shard));
    assert!(in_shard.iter().all(|id| shard.holds(*id)), "{in_shard:?}");
    assert_eq!(in_shard[0], 2);
    assert_eq!(
        sweep::cases::shard_len(spec.case_count(), Some(shard)),
        (0..10_000_000u64).filter(|id| shard.holds(*id)).count() as u64
    );
    assert!(spec.prepare(&ids).unwrap().iter().all(Result::is_ok));
    // The definition's fingerprint: the same file the same, another range another.
    assert_eq!(spec.fingerprint(), parse(text).unwrap().fingerprint());
    let other = parse(&text.replace("[1, 5000000]", "[2, 5000001]")).unwrap();
    assert_ne!(spec.fingerprint(), other.fingerprint());
}

/// A small sweep is checked whole before it runs; in a large one, a value the sample
/// does not reach is checked with its case, which is then invalid with the reason.
#[test]
fn a_bad_value_beyond_the_sample_is_its_case_invalid() {
    let mut list: Vec<String> = (0..100).map(|i| format!("{}.0", 4 + i)).collect();
    list[37] = "\"high\"".into();
    let text = format!(
        "[axes]\n\"scaling.tau_stop\" = [{}]\n\"sensors.seed\" = {{ range = [1, 100] }}\n",
        list.join(", ")
    );
    let spec = parse(&text).unwrap();
    assert_eq!(spec.case_count(), 10_000);
    // Value 37 is not among the 16 of the list checked up front.
    spec.check_fields().unwrap();
    let ids = spec.sample_ids(None);
    assert!(ids.iter().all(|id| id / 100 != 37), "{ids:?}");
    let checker = sweep::cases::Checker::new(&spec);
    let e = checker.check(3700).unwrap_err();
    assert!(
        e.contains("scaling.tau_stop") && e.contains("high") && !e.contains('\n'),
        "{e}"
    );
    assert!(checker.check(3600).is_ok());
    // A list of up to 64 values is checked whole: the same value is a located file error.
    let short = parse("[axes]\n\"scaling.tau_stop\" = [4.0, \"high\"]\n").unwrap();
    let e = short.check_fields().unwrap_err().to_string();
    assert!(
        e.contains("sweeps/x.toml:2: axes.\"scaling.tau_stop\"[1]"),
        "{e}"
    );
}

/// The batched loop (the default) gives every case the row it has with `--no-batch`, to
/// the bit (`wall_time_s` aside): groups of four with an invalid case among them, a case
/// on another integrator step (it runs alone inside its group) and runs of two lengths.
#[test]
fn batched_and_unbatched_sweeps_give_the_same_rows() {
    let spec = parse(
        "[axes]\n\"simulation.duration\" = [0.3, 0.2]\n\"scaling.tau_low\" = [2.0, 7.0]\n\"scaling.law\" = [\"linear\", \"second_order\"]\n\"simulation.substeps\" = [10, 8]\n",
    )
    .unwrap();
    let run_with = |no_batch: bool| {
        let dir = tempfile::tempdir().unwrap();
        let opts = sweep::Options {
            jobs: Some(2),
            no_batch,
            ..Default::default()
        };
        let outcome = sweep::run::run(&spec, dir.path(), &opts, |_, _| {}, |_, _| {}).unwrap();
        let (rows, _) = sweep::table::read_parquet(&outcome.table).unwrap();
        (outcome, rows)
    };
    let (batched, a) = run_with(false);
    let (alone, b) = run_with(true);
    assert_eq!((batched.ok, batched.invalid), (alone.ok, alone.invalid));
    assert!(batched.ok > 0 && batched.invalid > 0, "{batched:?}");
    assert_eq!(a.len(), b.len());
    for (ra, rb) in a.iter().zip(&b) {
        let keys: Vec<_> = ra.keys().filter(|k| *k != "wall_time_s").collect();
        assert_eq!(
            keys,
            rb.keys()
                .filter(|k| *k != "wall_time_s")
                .collect::<Vec<_>>()
        );
        for k in keys {
            // Debug form: NaN cells compare equal, floats to the last digit.
            let (x, y) = (format!("{:?}", ra[k]), format!("{:?}", rb[k]));
            assert_eq!(x, y, "case {:?}, {k}", ra.get("case_id"));
        }
    }
}
