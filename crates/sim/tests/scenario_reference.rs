//! `docs/guide/scenario-reference.md` is generated from one source: the schema in
//! `crates/sim/src/scenario/mod.rs` (section structs, field names, their `///` comments and
//! the units those comments give in parentheses), the enums those fields use (their
//! variants and `///` comments, wherever in `crates/*/src` they are defined) and the
//! defaults of `Scenario::default()` serialised with `toml`. This test renders the page and
//! fails if the committed one differs, or if a field has no doc comment.
//!
//! Regenerate with `SAFETRACK_WRITE_REFERENCE=1 cargo test -p safetrack-sim --test scenario_reference`.
//!
//! The parser is line based and reads only the project's own, rustfmt-formatted files: a
//! struct is `pub struct Name {` ... `}` at the start of a line, a field is one
//! `pub name: Type,` line, a doc comment is the run of `///` lines above an item.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use sim::Scenario;

const REGENERATE: &str =
    "SAFETRACK_WRITE_REFERENCE=1 cargo test -p safetrack-sim --test scenario_reference";

/// Fields that had no `///` comment when this test was written; the reference lists their
/// enum's values (with the variants' comments) in place of a meaning. The list may only
/// shrink: a field missing from it fails the test, and so does one listed that has gained
/// a comment.
const KNOWN_UNDOCUMENTED: &[&str] = &[];

/// `Scenario::default()` serialised, with the section a written scenario leaves out at
/// its default (`[output]`) put back.
fn defaults() -> toml::Table {
    let mut t = toml::Table::try_from(Scenario::default()).unwrap();
    let output = toml::Value::try_from(sim::scenario::OutputSpec::default()).unwrap();
    t.entry("output").or_insert(output);
    t
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// One `pub` field of a struct, with the `///` lines above it joined by spaces.
#[derive(Clone, Debug)]
struct Field {
    name: String,
    ty: String,
    doc: String,
}

/// A struct of the schema file: its doc comment and its `pub` fields in order.
#[derive(Clone, Debug)]
struct Struct {
    doc: String,
    fields: Vec<Field>,
}

/// One enum variant as it is written in TOML, with its doc comment.
#[derive(Clone, Debug)]
struct Variant {
    value: String,
    doc: String,
}

/// Pulls a `///` line's text, if the line is one.
fn doc_line(line: &str) -> Option<&str> {
    line.trim_start()
        .strip_prefix("///")
        .map(|d| d.strip_prefix(' ').unwrap_or(d))
}

fn join_doc(lines: &[String]) -> String {
    lines
        .iter()
        .map(|l| l.trim())
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Every `pub struct Name { ... }` of a file, by name.
fn parse_structs(text: &str) -> BTreeMap<String, Struct> {
    let mut out = BTreeMap::new();
    let mut doc: Vec<String> = Vec::new();
    let mut current: Option<(String, Struct)> = None;
    let mut field_doc: Vec<String> = Vec::new();
    for line in text.lines() {
        let trimmed = line.trim();
        if let Some((name, st)) = current.as_mut() {
            if line.starts_with('}') {
                out.insert(name.clone(), st.clone());
                current = None;
                continue;
            }
            if let Some(d) = doc_line(line) {
                field_doc.push(d.to_string());
            } else if let Some(rest) = trimmed.strip_prefix("pub ") {
                if let Some((fname, ty)) = rest.split_once(':') {
                    st.fields.push(Field {
                        name: fname.trim().to_string(),
                        ty: ty.trim().trim_end_matches(',').trim().to_string(),
                        doc: join_doc(&field_doc),
                    });
                }
                field_doc.clear();
            } else if !trimmed.starts_with("#[") {
                // A private field or a comment: its doc is not a pub field's.
                field_doc.clear();
            }
            continue;
        }
        if let Some(d) = doc_line(line) {
            doc.push(d.to_string());
        } else if let Some(rest) = line.strip_prefix("pub struct ") {
            if let Some(name) = rest.strip_suffix(" {") {
                current = Some((
                    name.trim().to_string(),
                    Struct {
                        doc: join_doc(&doc),
                        fields: Vec::new(),
                    },
                ));
                field_doc.clear();
            }
            doc.clear();
        } else if !trimmed.starts_with("#[") {
            doc.clear();
        }
    }
    out
}

/// serde's `rename_all = "snake_case"` of a variant name.
fn snake_case(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.extend(c.to_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// Every `pub enum Name { ... }` of a file with unit variants, by name, as TOML values.
fn parse_enums(text: &str, into: &mut BTreeMap<String, Vec<Variant>>) {
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        let Some(name) = lines[i]
            .strip_prefix("pub enum ")
            .and_then(|r| r.strip_suffix(" {"))
        else {
            i += 1;
            continue;
        };
        // The attributes above the enum decide how variants are spelled.
        let mut snake = false;
        let mut untagged = false;
        let mut k = i;
        while k > 0 && (lines[k - 1].starts_with("#[") || doc_line(lines[k - 1]).is_some()) {
            k -= 1;
            snake |= lines[k].contains("rename_all = \"snake_case\"");
            untagged |= lines[k].contains("untagged");
        }
        let mut variants = Vec::new();
        let mut doc: Vec<String> = Vec::new();
        let mut rename: Option<String> = None;
        i += 1;
        while i < lines.len() && !lines[i].starts_with('}') {
            let t = lines[i].trim();
            if let Some(d) = doc_line(t) {
                doc.push(d.to_string());
            } else if let Some(r) = t.strip_prefix("#[serde(rename = \"") {
                rename = r.split('"').next().map(str::to_string);
            } else if t.starts_with(|c: char| c.is_ascii_uppercase()) {
                let vname: String = t.chars().take_while(|c| c.is_alphanumeric()).collect();
                let value = rename.take().unwrap_or_else(|| {
                    if snake {
                        snake_case(&vname)
                    } else {
                        vname.clone()
                    }
                });
                variants.push(Variant {
                    value,
                    doc: join_doc(&doc),
                });
                doc.clear();
            }
            i += 1;
        }
        // An untagged enum is spelled by its contents (a word or a list), not its variants'
        // names: its field's comment says what it takes.
        if !untagged {
            into.insert(name.to_string(), variants);
        }
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The enums of every crate's `src`, by name.
fn all_enums() -> BTreeMap<String, Vec<Variant>> {
    let mut files = Vec::new();
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .collect();
    crates.sort();
    for c in crates {
        rust_files(&c, &mut files);
    }
    let mut enums = BTreeMap::new();
    for f in files {
        parse_enums(&std::fs::read_to_string(&f).unwrap(), &mut enums);
    }
    enums
}

/// The unit a doc comment gives: the first parenthesised group whose text before a comma
/// or semicolon is a unit (`s`, `N·m`, `m/s²`, `1/s`, `dimensionless`, ...).
fn unit_of(doc: &str) -> Option<String> {
    let is_atom = |a: &str| {
        let a = a.trim_end_matches(['²', '³']);
        ["m", "s", "kg", "N", "rad", "1"].contains(&a)
    };
    let mut rest = doc;
    while let Some(open) = rest.find('(') {
        let after = &rest[open + 1..];
        let Some(close) = after.find(')') else { break };
        let inner = &after[..close];
        // A unit follows a space: `q'(s)` is a function of s, not seconds.
        let spaced = rest[..open]
            .chars()
            .next_back()
            .is_none_or(char::is_whitespace);
        let head = inner.split([',', ';']).next().unwrap_or("").trim();
        let is_unit =
            head == "dimensionless" || (!head.is_empty() && head.split(['·', '/']).all(is_atom));
        if spaced && is_unit {
            return Some(head.to_string());
        }
        rest = &after[close + 1..];
    }
    None
}

/// A doc comment made fit for one Markdown table cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// A struct's doc without its `[section]: ` prefix and references to documents that are
/// not in the repository.
fn section_title(doc: &str) -> String {
    let mut d = doc.to_string();
    if let Some(i) = d.find("`: ") {
        if d.starts_with("`[") {
            d = d[i + 3..].to_string();
        }
    }
    // " (scenario.md §6, §7)" and " of scenario.md §2": there is no scenario.md to point to.
    while let Some(i) = d.find(" (scenario.md") {
        match d[i..].find(')') {
            Some(j) => d.replace_range(i..i + j + 1, ""),
            None => break,
        }
    }
    const OF: &str = " of scenario.md §";
    while let Some(i) = d.find(OF) {
        let digits = d[i + OF.len()..]
            .chars()
            .take_while(char::is_ascii_digit)
            .count();
        d.replace_range(i..i + OF.len() + digits, "");
    }
    let mut c = d.chars();
    match c.next() {
        Some(first) => first.to_uppercase().chain(c).collect(),
        None => d,
    }
}

/// The innermost type name: `Vec<Keyframe>` -> `Keyframe`, `control::ScalingLaw` -> `ScalingLaw`.
fn base_type(ty: &str) -> &str {
    let t = ty
        .trim_start_matches("Vec<")
        .trim_start_matches("Option<")
        .trim_end_matches('>');
    t.rsplit("::").next().unwrap_or(t)
}

struct Rendered {
    markdown: String,
    undocumented: Vec<String>,
}

/// The schema's source: the sections of mod.rs, the whole-arm contact ones of collision.rs,
/// pfl.rs's, the `[[disturbances]]` of disturbance.rs and the `[output]` of output.rs.
fn schema() -> String {
    [
        "mod.rs",
        "collision.rs",
        "pfl.rs",
        "disturbance.rs",
        "output.rs",
    ]
    .map(|f| std::fs::read_to_string(root().join("crates/sim/src/scenario").join(f)).unwrap())
    .join("\n")
}

fn render() -> Rendered {
    let schema = schema();
    let structs = parse_structs(&schema);
    let enums = all_enums();
    let defaults = defaults();
    let top = structs
        .get("Scenario")
        .expect("mod.rs defines `pub struct Scenario`");
    assert!(!top.fields.is_empty(), "no sections found in mod.rs");

    let mut md = String::new();
    md.push_str(
        "<!-- Generated by crates/sim/tests/scenario_reference.rs from crates/sim/src/scenario/mod.rs\n",
    );
    let _ = writeln!(
        md,
        "     and Scenario::default(); do not edit. Regenerate with\n     {REGENERATE} -->"
    );
    md.push_str(
        "\n# Scenario reference\n\n\
         Every field of a scenario file, by section. A field left out takes the default shown \
         (the seed scenario's, `scenarios/seed.toml`), so an empty file is the seed scenario; \
         a key not listed here is an error. Defaults are written as TOML. A relative \
         `robot.urdf` is resolved against the scenario file's folder. Any field can also be \
         set on the command line: `--set section.field=VALUE` (VALUE in TOML syntax).\n",
    );
    let mut undocumented = Vec::new();
    for section in &top.fields {
        let st = structs
            .get(base_type(&section.ty))
            .unwrap_or_else(|| panic!("no struct {} in mod.rs", section.ty));
        let table = defaults.get(&section.name).and_then(|v| v.as_table());
        // A list of tables (`[[obstacles]]`): each entry a table of these fields, none by
        // default.
        let listed_tables = section.ty.starts_with("Vec<");
        let (open, close) = if listed_tables {
            ("[[", "]]")
        } else {
            ("[", "]")
        };
        let _ = writeln!(
            md,
            "\n## {open}{}{close}\n\n{}\n\n| field | unit | default | meaning |\n| --- | --- | --- | --- |",
            section.name,
            section_title(&st.doc)
        );
        for f in &st.fields {
            let path = format!("{}.{}", section.name, f.name);
            if f.doc.is_empty() {
                undocumented.push(path.clone());
            }
            let default = match table.and_then(|t| t.get(&f.name)) {
                Some(v) => format!("`{v}`"),
                None if listed_tables && !f.ty.starts_with("Option<") => "see meaning".into(),
                None => "none".to_string(),
            };
            let mut meaning = f.doc.clone();
            // The enum's values, unless the field's comment already names each of them.
            let listed = |vs: &[Variant]| {
                vs.iter()
                    .all(|v| f.doc.contains(&format!("\"{}\"", v.value)))
            };
            if let Some(variants) = enums.get(base_type(&f.ty)).filter(|vs| !listed(vs)) {
                let values: Vec<String> = variants
                    .iter()
                    .map(|v| {
                        let doc = v.doc.trim_end_matches('.');
                        if doc.is_empty() {
                            format!("`\"{}\"`", v.value)
                        } else {
                            format!("`\"{}\"`: {doc}", v.value)
                        }
                    })
                    .collect();
                if !meaning.is_empty() {
                    meaning.push(' ');
                }
                let _ = write!(meaning, "One of {}.", values.join("; "));
            }
            let unit = unit_of(&f.doc).unwrap_or_else(|| "—".into());
            let _ = writeln!(
                md,
                "| `{}` | {} | {} | {} |",
                f.name,
                cell(&unit),
                cell(&default),
                cell(&meaning)
            );
            // A list of structs (the keyframes): their fields, each required in an entry.
            if let Some(inner) = structs.get(base_type(&f.ty)) {
                for g in &inner.fields {
                    let sub = format!("{path}[].{}", g.name);
                    if g.doc.is_empty() {
                        undocumented.push(sub);
                    }
                    let _ = writeln!(
                        md,
                        "| `{}[].{}` | {} | required in each entry | {} |",
                        f.name,
                        g.name,
                        cell(&unit_of(&g.doc).unwrap_or_else(|| "—".into())),
                        cell(&g.doc)
                    );
                }
            }
        }
        // A default the schema file does not list would be a field this parser missed.
        if let Some(t) = table {
            for key in t.keys() {
                assert!(
                    st.fields.iter().any(|f| &f.name == key),
                    "{}.{key} is serialised but the parser of mod.rs did not find it",
                    section.name
                );
            }
        }
    }
    Rendered {
        markdown: md,
        undocumented,
    }
}

#[test]
fn the_committed_reference_is_generated_from_the_schema() {
    let rendered = render().markdown;
    let path = root().join("docs/guide/scenario-reference.md");
    if std::env::var_os("SAFETRACK_WRITE_REFERENCE").is_some() {
        std::fs::write(&path, &rendered).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != rendered {
        let line = committed
            .lines()
            .zip(rendered.lines())
            .position(|(a, b)| a != b)
            .map_or(
                committed.lines().count().min(rendered.lines().count()),
                |i| i,
            )
            + 1;
        panic!(
            "docs/guide/scenario-reference.md is not what the schema generates (first \
             difference at line {line}); regenerate it with\n    {REGENERATE}"
        );
    }
}

#[test]
fn every_field_has_a_doc_comment() {
    let undocumented = render().undocumented;
    let new: Vec<&String> = undocumented
        .iter()
        .filter(|f| !KNOWN_UNDOCUMENTED.contains(&f.as_str()))
        .collect();
    assert!(
        new.is_empty(),
        "scenario fields without a `///` comment in crates/sim/src/scenario/mod.rs: {new:?}; \
         write one (with the unit in parentheses, e.g. \"(s)\")"
    );
    let fixed: Vec<&&str> = KNOWN_UNDOCUMENTED
        .iter()
        .filter(|f| !undocumented.iter().any(|u| u == *f))
        .collect();
    assert!(
        fixed.is_empty(),
        "{fixed:?} now have a doc comment: remove them from KNOWN_UNDOCUMENTED in this test"
    );
}

#[test]
fn the_parser_finds_what_the_schema_has() {
    let schema = schema();
    let structs = parse_structs(&schema);
    // The sections are those `Scenario` serialises, in the same number.
    let defaults = defaults();
    let sections: Vec<&str> = structs["Scenario"]
        .fields
        .iter()
        .map(|f| f.name.as_str())
        .collect();
    assert_eq!(sections.len(), defaults.len(), "{sections:?}");
    for key in defaults.keys() {
        assert!(sections.contains(&key.as_str()), "section {key} not parsed");
    }
    let traj = &structs["Trajectory"];
    let q0 = traj.fields.iter().find(|f| f.name == "q0").unwrap();
    assert_eq!(q0.ty, "Vec<f64>");
    assert_eq!(unit_of(&q0.doc).as_deref(), Some("rad"));
    let enums = all_enums();
    let est: Vec<&str> = enums["EstimatorKind"]
        .iter()
        .map(|v| v.value.as_str())
        .collect();
    assert_eq!(est, ["seed", "momentum"]);
    assert_eq!(
        enums["Integrator"][1].value, "semi_implicit_euler",
        "snake_case of SemiImplicitEuler"
    );
}

#[test]
fn units_are_read_from_the_comments() {
    assert_eq!(unit_of("Duration of the motion (s).").as_deref(), Some("s"));
    assert_eq!(
        unit_of("Gravity in the world frame (m/s²).").as_deref(),
        Some("m/s²")
    );
    assert_eq!(
        unit_of("A point of the plane (m, world).").as_deref(),
        Some("m")
    );
    assert_eq!(unit_of("Damping c_d (N·s/m).").as_deref(), Some("N·s/m"));
    assert_eq!(unit_of("Gain K (1/s), used when").as_deref(), Some("1/s"));
    assert_eq!(
        unit_of("Removed in order (as MATLAB's `removeBody`)."),
        None,
        "a parenthesis that is not a unit"
    );
    assert_eq!(
        unit_of("Joint speed (rad/s) over which it is regularised (tanh).").as_deref(),
        Some("rad/s")
    );
    assert_eq!(unit_of("Seed of the noise generator."), None);
    assert_eq!(
        unit_of("`\"scaled\"`: q̇d = q'(s) ṡ; `\"seed\"`: q̇d = q'(s)."),
        None
    );
}
