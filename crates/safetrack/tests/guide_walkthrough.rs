//! The guide (`docs/guide/*.md`) run as written, so it cannot drift from the binary.
//!
//! Each page's fenced `sh` blocks are its commands. A line is `safetrack ARGS...`, or
//! `echo 'TEXT' | safetrack ARGS...` (TEXT on stdin); `# ...` lines are comments, and a
//! command that ends in `# fails with: TEXT` must exit non-zero with TEXT on stderr. Any
//! other line fails this test, so the pages hold no command that is not run. Arguments
//! are split like a shell does for these lines (single and double quotes).
//!
//! The commands of one page run in order, in one temporary folder that holds copies of
//! the files they name (`models/ur5.urdf`, `docs/guide/ur5_wall.toml`), as if from the
//! repository root. A `text` block right after an `sh` block is output of that block's
//! last command: each of its lines must be a line of the output (runs of spaces count as
//! one), where `…` stands for any text. Every path under an `--out` folder that a page
//! names in backticks must exist after its commands ran. Then each page's own promises
//! are checked below.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn page(name: &str) -> String {
    std::fs::read_to_string(repo().join("docs/guide").join(name)).unwrap()
}

/// A fenced code block: its info string, its text and the line its fence opens on.
#[derive(Debug)]
struct Block {
    lang: String,
    body: String,
    line: usize,
    /// Only blank lines between the previous block's closing fence and this one.
    follows_previous: bool,
}

fn blocks(md: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<Block> = None;
    let mut blank_run_since_close = false;
    for (i, line) in md.lines().enumerate() {
        if let Some(b) = open.as_mut() {
            if line.trim_start().starts_with("```") {
                out.push(open.take().unwrap());
                blank_run_since_close = true;
            } else {
                b.body.push_str(line);
                b.body.push('\n');
            }
        } else if let Some(lang) = line.trim_start().strip_prefix("```") {
            open = Some(Block {
                lang: lang.trim().to_string(),
                body: String::new(),
                line: i + 1,
                follows_previous: blank_run_since_close,
            });
        } else if !line.trim().is_empty() {
            blank_run_since_close = false;
        }
    }
    assert!(open.is_none(), "a code block is not closed");
    out
}

/// Splits a command line into words: whitespace separates, quotes group, and an unquoted
/// `#` starts a comment (returned separately).
fn words(line: &str) -> (Vec<String>, Option<String>) {
    let mut out = Vec::new();
    let mut word = String::new();
    let mut in_word = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\'' => {
                in_word = true;
                for q in chars.by_ref() {
                    if q == '\'' {
                        break;
                    }
                    word.push(q);
                }
            }
            '"' => {
                in_word = true;
                while let Some(q) = chars.next() {
                    match q {
                        '"' => break,
                        '\\' if chars.peek() == Some(&'"') => word.push(chars.next().unwrap()),
                        _ => word.push(q),
                    }
                }
            }
            '#' if !in_word => {
                let comment: String = chars.collect();
                return (out, Some(comment.trim().to_string()));
            }
            c if c.is_whitespace() => {
                if in_word {
                    out.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            c => {
                in_word = true;
                word.push(c);
            }
        }
    }
    if in_word {
        out.push(word);
    }
    (out, None)
}

#[derive(Debug, Clone)]
struct Step {
    text: String,
    stdin: Option<String>,
    args: Vec<String>,
    fails_with: Option<String>,
}

fn parse_step(line: &str, page: &str, at: usize) -> Step {
    let (mut w, comment) = words(line);
    let mut stdin = None;
    if w.first().map(String::as_str) == Some("echo") {
        assert!(
            w.len() >= 4 && w[2] == "|",
            "{page}:{at}: only `echo 'TEXT' | safetrack ...` may pipe: {line}"
        );
        stdin = Some(format!("{}\n", w[1]));
        w.drain(..3);
    }
    assert!(
        w.first().map(String::as_str) == Some("safetrack"),
        "{page}:{at}: an sh block of the guide holds only safetrack commands: {line}"
    );
    let fails_with =
        comment.and_then(|c| c.strip_prefix("fails with:").map(|t| t.trim().to_string()));
    Step {
        text: line.to_string(),
        stdin,
        args: w[1..].to_vec(),
        fails_with,
    }
}

#[derive(Debug)]
struct Ran {
    step: Step,
    stdout: String,
    stderr: String,
}

impl Ran {
    fn json(&self) -> Value {
        let line = self.stdout.lines().next().unwrap_or_default();
        serde_json::from_str(line)
            .unwrap_or_else(|e| panic!("`{}` printed no JSON line ({e})", self.step.text))
    }

    fn out_dir(&self) -> Option<&str> {
        let i = self.step.args.iter().position(|a| a == "--out")?;
        self.step.args.get(i + 1).map(String::as_str)
    }
}

/// Collapses runs of whitespace, for comparing table lines whatever their padding.
fn squash(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Whether one output line matches one expected line (`…` = any text).
fn line_matches(expected: &str, actual: &str) -> bool {
    let (expected, actual) = (squash(expected), squash(actual));
    let parts: Vec<&str> = expected.split('…').collect();
    if parts.len() == 1 {
        return expected == actual;
    }
    let last = parts.len() - 1;
    let mut rest = actual.as_str();
    for (k, part) in parts.iter().enumerate() {
        let part = part.trim();
        let found = if k == 0 {
            rest.strip_prefix(part)
        } else if k == last {
            // The last piece ends the line (an empty one: anything may follow).
            rest.strip_suffix(part).map(|_| "")
        } else {
            rest.find(part).map(|i| &rest[i + part.len()..])
        };
        match found {
            Some(r) => rest = r,
            None => return false,
        }
    }
    true
}

/// A temporary folder laid out like the repository for the files the guide uses.
fn workspace() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    for file in ["models/ur5.urdf", "docs/guide/ur5_wall.toml"] {
        let to = tmp.path().join(file);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(repo().join(file), &to).unwrap();
    }
    tmp
}

/// Runs every command of a page in `dir` and checks the outputs the page shows.
fn run_page(name: &str, dir: &Path) -> Vec<Ran> {
    let md = page(name);
    let bs = blocks(&md);
    let mut ran: Vec<Ran> = Vec::new();
    for (k, b) in bs.iter().enumerate() {
        if b.lang == "sh" {
            for (n, line) in b.body.lines().enumerate() {
                let t = line.trim();
                if t.is_empty() || t.starts_with('#') {
                    continue;
                }
                let step = parse_step(t, name, b.line + 1 + n);
                let mut child = Command::new(env!("CARGO_BIN_EXE_safetrack"))
                    .args(&step.args)
                    .current_dir(dir)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::piped())
                    .stderr(Stdio::piped())
                    .spawn()
                    .expect("the binary starts");
                {
                    use std::io::Write;
                    let mut input = child.stdin.take().unwrap();
                    if let Some(text) = &step.stdin {
                        input.write_all(text.as_bytes()).unwrap();
                    }
                }
                let out = child.wait_with_output().unwrap();
                let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
                let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
                match &step.fails_with {
                    Some(text) => {
                        assert!(
                            !out.status.success(),
                            "{name}: `{}` was to fail but succeeded",
                            step.text
                        );
                        assert!(
                            stderr.contains(text.as_str()),
                            "{name}: `{}` failed without \"{text}\":\n{stderr}",
                            step.text
                        );
                    }
                    None => assert!(
                        out.status.success(),
                        "{name}: `{}` failed ({}):\n{stderr}",
                        step.text,
                        out.status
                    ),
                }
                ran.push(Ran {
                    step,
                    stdout,
                    stderr,
                });
            }
        } else if b.lang == "text" && k > 0 && bs[k - 1].lang == "sh" && b.follows_previous {
            let last = ran.last().expect("a text block after a command");
            let output: Vec<&str> = last.stdout.lines().chain(last.stderr.lines()).collect();
            for expected in b.body.lines().filter(|l| !l.trim().is_empty()) {
                assert!(
                    output.iter().any(|a| line_matches(expected, a)),
                    "{name}:{}: `{}` did not print\n    {expected}\nit printed:\n{}",
                    b.line,
                    last.step.text,
                    last.stdout
                );
            }
        }
    }
    // Paths named in backticks under an output folder exist.
    let outs: Vec<String> = ran
        .iter()
        .filter(|r| r.step.fails_with.is_none())
        .filter_map(|r| r.out_dir().map(str::to_string))
        .collect();
    for piece in md.split('`').skip(1).step_by(2) {
        if let Some(out) = outs.iter().find(|o| piece.starts_with(&format!("{o}/"))) {
            assert!(
                dir.join(piece).exists(),
                "{name} names `{piece}`, which `--out {out}` did not write"
            );
        }
    }
    ran
}

fn commands_with<'a>(ran: &'a [Ran], word: &str) -> Vec<&'a Ran> {
    ran.iter()
        .filter(|r| r.step.args.iter().any(|a| a == word))
        .collect()
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The "scaling off" and "scaling on" cells, as numbers, of the comparison table's row
/// whose label starts with `label` (columns found by their headers).
fn table_row(table: &str, label: &str) -> (f64, f64) {
    let cells = |line: &str| -> Vec<String> {
        line.trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_string())
            .collect()
    };
    let header = cells(
        table
            .lines()
            .find(|l| l.contains("| scaling off"))
            .unwrap_or_else(|| panic!("no header with \"scaling off\" in\n{table}")),
    );
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column \"{name}\" in {header:?}"))
    };
    let row = cells(
        table
            .lines()
            .find(|l| l.trim_start_matches('|').trim().starts_with(label))
            .unwrap_or_else(|| panic!("no row \"{label}\" in\n{table}")),
    );
    let number = |i: usize| -> f64 {
        row[i]
            .parse()
            .unwrap_or_else(|_| panic!("row \"{label}\": {:?} is not a number", row[i]))
    };
    (number(column("scaling off")), number(column("scaling on")))
}

/// The unit a page's table gives `name` (a backticked name in a row's first cell), with
/// every way of writing "no unit" as `"1"`.
fn unit_in_page(md: &str, name: &str) -> Option<String> {
    let quoted = format!("`{name}`");
    md.lines().find_map(|l| {
        let cells: Vec<&str> = l
            .trim()
            .trim_matches('|')
            .split('|')
            .map(str::trim)
            .collect();
        let names = cells.first()?;
        let listed = names.split(',').any(|n| n.trim() == quoted);
        listed.then(|| cells.get(1).map(|u| no_unit_as_one(u)))?
    })
}

fn no_unit_as_one(unit: &str) -> String {
    match unit.trim() {
        "—" | "-" | "0/1" | "" => "1".into(),
        u => u.into(),
    }
}

fn tool0(r: &Ran) -> [f64; 3] {
    let t = &r.json()["frames"]["tool0"]["translation"];
    [0, 1, 2].map(|k| t[k].as_f64().unwrap())
}

#[test]
fn your_own_robot_runs_as_written() {
    let name = "your-own-robot.md";
    let tmp = workspace();
    let ran = run_page(name, tmp.path());
    let md = page(name);
    let scenario_path = repo().join("docs/guide/ur5_wall.toml");
    let sc = sim::Scenario::from_file(&scenario_path).unwrap();

    // §1: the joint order and the contact frame the scenario uses.
    let info_run = ran
        .iter()
        .find(|r| {
            r.step.args.contains(&"models/ur5.urdf".into())
                && r.step.args.contains(&"--info".into())
        })
        .expect("the page lists the UR5's joints");
    assert!(
        info_run.stderr.is_empty(),
        "the UR5 loads with no warning: {}",
        info_run.stderr
    );
    let info = info_run.json();
    assert_eq!(info["dof"], 6);
    assert_eq!(sc.trajectory.q0.len(), 6);
    let frames: Vec<&str> = info["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert!(frames.contains(&sc.contact.frame.as_str()), "{frames:?}");

    // §2: removing the Sawyer's head removes one joint.
    let sawyer = commands_with(&ran, "builtin:sawyer");
    assert!(sawyer[0].stderr.is_empty(), "{}", sawyer[0].stderr);
    let without_head = sawyer[0].json();
    let names: Vec<&str> = without_head["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap())
        .collect();
    assert_eq!(names.len(), 7);
    assert!(!names.contains(&"head_pan"));

    // §4: the poses asked for are q0, the midpoint and q1 of the scenario, the table shows
    // them, and the wall lies between the start and the goal.
    let poses: Vec<&Ran> = ran.iter().filter(|r| r.step.stdin.is_some()).collect();
    assert_eq!(poses.len(), 3, "start, half-time and goal");
    let q_of = |r: &Ran| -> Vec<f64> {
        let v: Value = serde_json::from_str(r.step.stdin.as_ref().unwrap()).unwrap();
        v["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (q0, q1) = (&sc.trajectory.q0, &sc.trajectory.q1);
    assert_eq!(&q_of(poses[0]), q0);
    assert_eq!(&q_of(poses[2]), q1);
    for ((m, a), b) in q_of(poses[1]).iter().zip(q0).zip(q1) {
        assert!(
            (m - (a + b) / 2.0).abs() < 1e-12,
            "the midpoint is (q0 + q1) / 2"
        );
    }
    let rows: Vec<Vec<f64>> = md
        .lines()
        .skip_while(|l| !l.starts_with("| q | tool0 x (m)"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.split('|')
                .filter_map(|c| c.trim().parse::<f64>().ok())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 3, "the pose table has a row per command");
    for (row, r) in rows.iter().zip(&poses) {
        let p = tool0(r);
        for k in 0..3 {
            assert!(
                (row[k] - p[k]).abs() < 5e-4,
                "pose table {row:?} vs the output {p:?}"
            );
        }
    }
    let n = nalgebra::Vector3::from(sc.obstacle.normal).normalize();
    let wall = nalgebra::Vector3::from(sc.obstacle.point);
    let gap = |r: &Ran| n.dot(&(nalgebra::Vector3::from(tool0(r)) - wall));
    let r = sc.contact.radius;
    assert!(gap(poses[0]) > r, "the sphere starts clear of the wall");
    assert!(gap(poses[2]) < -0.2, "the goal lies 0.21 m behind the wall");
    assert!(gap(poses[2]) > -0.22);

    // §5: the file shown is the file.
    let shown = blocks(&md)
        .into_iter()
        .find(|b| b.lang == "toml")
        .expect("the page shows the scenario");
    assert_eq!(
        shown.body,
        std::fs::read_to_string(&scenario_path).unwrap(),
        "{name} shows docs/guide/ur5_wall.toml as it is"
    );

    // §6: one run reaches the wall.
    let run = ran
        .iter()
        .find(|r| r.step.args[0] == "run" && r.step.fails_with.is_none())
        .unwrap();
    let summary = read_json(&tmp.path().join(run.out_dir().unwrap()).join("summary.json"));
    assert!(summary["first_contact_time"].is_f64(), "{summary}");
    assert_eq!(summary["status"], "ok");

    // §7: scaling lowers the sustained force, not the impact.
    let compare = ran.iter().find(|r| r.step.args[0] == "compare").unwrap();
    let out = tmp.path().join(compare.out_dir().unwrap());
    let table = std::fs::read_to_string(out.join("comparison.md")).unwrap();
    let (off, on) = table_row(&table, "mean contact force, last 0.5 s");
    assert!(on < off / 2.0, "sustained force {off} N off vs {on} N on");
    let (peak_off, peak_on) = table_row(&table, "peak contact force");
    assert!((peak_off - peak_on).abs() < 1.0, "the impact is the same");
    let (s_off, s_on) = table_row(&table, "final time stamp");
    assert!(s_on < s_off / 2.0, "the time stamp stops with scaling on");
    let off_json = read_json(&out.join("scaling_off/summary.json"));
    let on_json = read_json(&out.join("scaling_on/summary.json"));
    assert_eq!(off_json["scaling_enabled"], false);
    assert_eq!(on_json["scaling_enabled"], true);
    assert!(
        on_json["mean_contact_force_last_0_5s"].as_f64()
            < off_json["mean_contact_force_last_0_5s"].as_f64()
    );
    for run in [&off_json, &on_json] {
        let onsets = run["contact_onsets"].as_u64().unwrap();
        assert!(
            (2..=3).contains(&onsets),
            "the page says the tool bounces once or twice: {onsets}"
        );
    }
    let (t_off, t_on) = table_row(&table, "first contact time");
    assert_eq!(t_off, t_on, "the first contact is the same in both runs");
}

/// Every `key` of a real summary.json and every column of a real log.csv is explained.
#[test]
fn what_the_numbers_mean_runs_and_covers_every_key_and_column() {
    let name = "what-the-numbers-mean.md";
    let tmp = workspace();
    let ran = run_page(name, tmp.path());
    let md = page(name);
    let explained = |thing: &str| md.contains(&format!("`{thing}`"));
    let run = tmp.path().join(ran[0].out_dir().unwrap());
    let summary = read_json(&run.join("summary.json"));
    for key in summary.as_object().unwrap().keys() {
        assert!(
            explained(key),
            "{name} does not explain summary.json's `{key}`"
        );
    }
    // The units the page gives are those the run states.
    let units = summary["units"]
        .as_object()
        .expect("summary.json has units");
    for (key, unit) in units {
        assert_eq!(
            unit_in_page(&md, key),
            Some(no_unit_as_one(unit.as_str().unwrap())),
            "{name} gives summary.json's `{key}` another unit than the run"
        );
    }
    let log = std::fs::read_to_string(run.join("log.csv")).unwrap();
    let header = log.lines().next().unwrap();
    let joints: Vec<String> = summary["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap().to_string())
        .collect();
    for column in header.split(',') {
        let group = joints
            .iter()
            .find_map(|j| column.strip_suffix(&format!("_{j}")))
            .map(|g| format!("{g}_JOINT"));
        let shown = match &group {
            Some(g) => explained(g),
            None => explained(column),
        };
        assert!(shown, "{name} does not explain log.csv's `{column}`");
    }
    let column_units = read_json(&run.join("log.units.json"));
    let column_units = column_units.as_object().unwrap();
    assert_eq!(column_units.len(), header.split(',').count());
    for (column, unit) in column_units {
        let joint = joints
            .iter()
            .find_map(|j| column.strip_suffix(&format!("_{j}")));
        let row = joint.map_or(column.clone(), |g| format!("{g}_JOINT"));
        // A link column's unit is `index: LEGEND`; the page gives the unit, not the legend.
        let unit = unit.as_str().unwrap().split(':').next().unwrap();
        assert_eq!(
            unit_in_page(&md, &row),
            Some(no_unit_as_one(unit)),
            "{name} gives log.csv's `{column}` another unit than log.units.json"
        );
    }
    // The figure's numbers are this run's.
    for (key, text) in [
        ("peak_contact_force", "216 N"),
        ("first_contact_time", "1.45 s"),
        ("final_time_stamp", "1.65 s"),
        ("mean_contact_force_last_0_5s", "15.9 N"),
        ("first_reaction_time", "1.456 s"),
    ] {
        let v = summary[key].as_f64().unwrap();
        let unit = text.split(' ').nth(1).unwrap();
        let digits = text.split(' ').next().unwrap();
        let decimals = digits.split('.').nth(1).map_or(0, str::len);
        assert_eq!(
            format!("{v:.decimals$} {unit}"),
            text,
            "{name} quotes {key} as {text}"
        );
        assert!(md.contains(text), "{name} quotes {text}");
    }
    assert_eq!(
        summary["contact_onsets"].as_u64(),
        Some(2),
        "{name} counts one bounce"
    );
    assert!(repo().join("docs/guide/seed_annotated.png").exists());
}

/// A Markdown heading's anchor as GitHub makes it: lower case, spaces to dashes, other
/// punctuation dropped.
fn slug(heading: &str) -> String {
    heading
        .trim_start_matches('#')
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The index runs, and every relative link of the guide's pages points at a file (and,
/// with an anchor, at one of its headings).
#[test]
fn the_index_runs_and_links_resolve() {
    let tmp = workspace();
    run_page("README.md", tmp.path());
    let dir = repo().join("docs/guide");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "md") {
            continue;
        }
        let md = std::fs::read_to_string(&path).unwrap();
        for piece in md.split("](").skip(1) {
            let target = piece.split(')').next().unwrap();
            if target.contains("://") || target.starts_with('#') {
                continue;
            }
            let (file, anchor) = target.split_once('#').unwrap_or((target, ""));
            assert!(
                dir.join(file).exists(),
                "{} links to {target}, which does not exist",
                path.display()
            );
            if !anchor.is_empty() && file.ends_with(".md") {
                let page = std::fs::read_to_string(dir.join(file)).unwrap();
                assert!(
                    page.lines()
                        .any(|l| l.starts_with('#') && slug(l) == anchor),
                    "{} links to {target}: {file} has no heading of that anchor",
                    path.display()
                );
            }
        }
    }
    let top = std::fs::read_to_string(repo().join("README.md")).unwrap();
    assert!(
        top.contains("docs/guide/README.md"),
        "the top README links to the guide"
    );
}

#[test]
fn command_lines_split_like_a_shell() {
    let (w, c) = words(r#"safetrack run --set 'contact.frame="tool"' --out bad  # fails with: x"#);
    assert_eq!(
        w,
        [
            "safetrack",
            "run",
            "--set",
            "contact.frame=\"tool\"",
            "--out",
            "bad"
        ]
    );
    assert_eq!(c.as_deref(), Some("fails with: x"));
    let (w, _) = words(r#"echo '{"q": [0, 1]}' | safetrack dynamics"#);
    assert_eq!(w, ["echo", "{\"q\": [0, 1]}", "|", "safetrack", "dynamics"]);
    let (w, c) = words("safetrack run --set 'a=\"#1\"'");
    assert_eq!(w, ["safetrack", "run", "--set", "a=\"#1\""]);
    assert_eq!(c, None);
    assert!(line_matches("| a | 1.0 | 2.0 |", "| a     | 1.0  |  2.0 |"));
    assert!(line_matches("peak 1 N, …", "peak 1 N, first 2 s"));
    assert!(line_matches(
        "{\"dof\":7,…\"j\":[1]}",
        "{\"dof\":7,\"x\":0,\"j\":[1]}"
    ));
    assert!(!line_matches(
        "{\"dof\":7,…\"j\":[1]}",
        "{\"dof\":8,\"x\":0,\"j\":[1]}"
    ));
    assert!(!line_matches("peak 1 N", "peak 1 N, first 2 s"));
}
