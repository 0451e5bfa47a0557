//! The sweep file: a base scenario, `[axes]` whose cartesian product is the grid, an
//! optional `[random]` Monte Carlo block on top, and an optional `[report]` section.
//!
//! ```toml
//! scenario = "../scenarios/seed.toml"          # the base, relative to this file
//! [axes]
//! "scaling.tau_stop" = [3.0, 4.0, 6.0]          # a list of values (any --set field)
//! "sensors.seed"     = { range = [1, 20] }      # integers, both ends included
//! "obstacle.offset"  = { from = 0.0, to = 0.1, steps = 5 }   # floats, both ends included
//! [random]
//! n = 200
//! seed = 7
//! "plant.payload_mass" = { uniform = [0.0, 0.5] }
//! [report]
//! metric = "mean_contact_force_last_0_5s"      # best cases: lowest first
//! tune = ["scaling.tau_low", "scaling.tau_stop"]
//! ```
//!
//! Every error is one line naming the sweep file, the line and the field.

use std::path::{Path, PathBuf};

use sim::Scenario;
use toml::de::{DeTable, DeValue};

use crate::SweepError;

/// Largest sweep file read (bytes): 16 MiB, as a scenario file
/// ([`sim::MAX_SCENARIO_BYTES`]).
pub const MAX_SPEC_BYTES: u64 = sim::MAX_SCENARIO_BYTES;

/// Most cases one sweep may hold: a typo (`range = [1, 1e9]`) is refused before anything
/// is allocated.
pub const MAX_CASES: u64 = 10_000_000;

/// A parsed sweep file (its cases are [`crate::cases`]').
#[derive(Clone, Debug)]
pub struct Spec {
    /// The sweep file as the user named it (error messages, the page).
    pub path: PathBuf,
    /// The text of the sweep file (its fingerprint and the lines of its fields).
    pub text: String,
    /// The base scenario, parsed from `scenario` (not yet validated: each case is).
    pub base: Scenario,
    /// The grid, first axis slowest.
    pub axes: Vec<Axis>,
    pub random: Option<Random>,
    pub report: ReportSpec,
}

/// One axis of the grid: a scenario field and its values, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub field: String,
    pub values: Values,
}

/// The values of an axis: listed in the file, or generated (kept as their rule, so an axis
/// of ten million seeds takes no memory and case `id` is found from its index alone).
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// Each value as the file lists it, with its 1-based line.
    List {
        values: Vec<toml::Value>,
        lines: Vec<usize>,
    },
    /// `{ range = [first, first + count - 1] }`: integers, given on `line`.
    Range { first: i64, count: u64, line: usize },
    /// `{ from, to, steps }`: `steps` floats, both ends included, given on `line`.
    Steps {
        from: f64,
        to: f64,
        steps: u64,
        line: usize,
    },
}

impl Values {
    /// How many values.
    pub fn len(&self) -> u64 {
        match self {
            Values::List { values, .. } => values.len() as u64,
            Values::Range { count, .. } => *count,
            Values::Steps { steps, .. } => *steps,
        }
    }

    /// Never true: an axis has a value at least (the file is refused otherwise).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` (< [`Values::len`]).
    pub fn get(&self, i: u64) -> toml::Value {
        match self {
            Values::List { values, .. } => values[i as usize].clone(),
            Values::Range { first, .. } => toml::Value::Integer(first + i as i64),
            // from + i (to − from) / (steps − 1), the last exactly `to`.
            Values::Steps {
                from, to, steps, ..
            } => toml::Value::Float(if i + 1 == *steps {
                *to
            } else {
                from + (to - from) * i as f64 / (*steps - 1) as f64
            }),
        }
    }

    /// The 1-based line of value `i` in the sweep file (the key's for a generated one).
    pub fn line(&self, i: u64) -> usize {
        match self {
            Values::List { lines, .. } => lines[i as usize],
            Values::Range { line, .. } | Values::Steps { line, .. } => *line,
        }
    }

    /// Every value, in order.
    pub fn iter(&self) -> impl Iterator<Item = toml::Value> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }
}

/// `[random]`: `n` draws per grid point, the same `n` draws at every grid point (common
/// random numbers, so grid points compare on equal noise).
#[derive(Clone, Debug, PartialEq)]
pub struct Random {
    pub n: u64,
    pub seed: u64,
    pub fields: Vec<RandomField>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RandomField {
    pub field: String,
    pub dist: Dist,
    pub line: usize,
}

/// A distribution of `[random]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dist {
    /// Uniform on [a, b) (floats).
    Uniform(f64, f64),
    /// Uniform on {a, …, b} (integer bounds: seeds, counts).
    UniformInt(i64, i64),
}

/// `[report]`: what the page ranks by and which fields a user tunes (the points of the
/// trade-off plot).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReportSpec {
    pub metric: Option<String>,
    /// The `metric` the file gives and its line (`metric` differs once `--metric` has
    /// replaced it), to locate a refused one.
    pub file_metric: Option<(String, usize)>,
    pub tune: Vec<String>,
}

impl Spec {
    /// Reads and parses a sweep file, and the base scenario it names.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Spec, SweepError> {
        let path = path.as_ref();
        let text =
            dynamics::read_regular_text(path, MAX_SPEC_BYTES, "sweep file").map_err(|e| {
                SweepError::Spec {
                    file: path.display().to_string(),
                    line: None,
                    field: String::new(),
                    message: match e {
                        dynamics::FileError::Io(e) => format!("cannot read the sweep file: {e}"),
                        e => format!("the sweep file {e}"),
                    },
                }
            })?;
        Self::from_str_at(&text, path)
    }

    /// Parses sweep text as if read from `path` (the base scenario is relative to its
    /// folder).
    pub fn from_str_at(text: &str, path: &Path) -> Result<Spec, SweepError> {
        let file = path.display().to_string();
        let err = |line: Option<usize>, field: &str, message: String| SweepError::Spec {
            file: file.clone(),
            line,
            field: field.to_string(),
            message,
        };
        let doc = match DeTable::parse(text) {
            Ok(d) => d,
            Err(e) => {
                let line = e.span().map(|s| line_of(text, s.start));
                return Err(err(line, "", one_line(e.message())));
            }
        };
        let root = doc.get_ref();
        let mut scenario: Option<(String, usize)> = None;
        let mut axes = Vec::new();
        let mut random = None;
        let mut report = ReportSpec::default();
        for (key, value) in ordered(root) {
            let name = key.get_ref().as_ref();
            let line = line_of(text, key.span().start);
            match (name, value.get_ref()) {
                ("scenario", DeValue::String(s)) => scenario = Some((s.to_string(), line)),
                ("scenario", _) => {
                    return Err(err(
                        Some(line),
                        "scenario",
                        "must be a file path (a string)".into(),
                    ))
                }
                ("axes", DeValue::Table(t)) => axes = parse_axes(text, t, &err)?,
                ("random", DeValue::Table(t)) => random = Some(parse_random(text, t, &err)?),
                ("report", DeValue::Table(t)) => report = parse_report(text, t, &err)?,
                ("axes" | "random" | "report", _) => {
                    return Err(err(Some(line), name, "must be a table".into()))
                }
                _ => {
                    return Err(err(
                        Some(line),
                        name,
                        "unknown field; known: scenario, axes, random, report".into(),
                    ))
                }
            }
        }
        let base = match &scenario {
            None => Scenario::seed(),
            Some((s, _)) if s == "builtin:seed" => Scenario::seed(),
            Some((s, line)) => {
                let p = Path::new(s);
                let resolved = if p.is_absolute() {
                    p.to_path_buf()
                } else {
                    path.parent().unwrap_or(Path::new("")).join(p)
                };
                // A FIFO or a folder is not "no such file": say what it is (the read
                // itself refuses it too, by its type, unopened).
                match dynamics::regular_file_kind(&resolved) {
                    Ok(true) => {}
                    Ok(false) => {
                        return Err(err(
                            Some(*line),
                            "scenario",
                            format!("{}: no such scenario file", resolved.display()),
                        ))
                    }
                    Err(e) => {
                        return Err(err(
                            Some(*line),
                            "scenario",
                            format!("{}: {e}", resolved.display()),
                        ))
                    }
                }
                Scenario::from_file(&resolved).map_err(|e| SweepError::Scenario(e.to_string()))?
            }
        };
        let mut seen: Vec<(&str, usize)> = Vec::new();
        let fields = axes
            .iter()
            .map(|a: &Axis| (a.field.as_str(), a.values.line(0)))
            .chain(
                random
                    .iter()
                    .flat_map(|r: &Random| r.fields.iter().map(|f| (f.field.as_str(), f.line))),
            );
        for (f, line) in fields {
            if let Some((_, first)) = seen.iter().find(|(s, _)| *s == f) {
                return Err(err(
                    Some(line),
                    f,
                    format!("is swept twice (also on line {first})"),
                ));
            }
            seen.push((f, line));
        }
        for t in &report.tune {
            if !seen.iter().any(|(s, _)| s == t) {
                return Err(err(
                    line_of_key(text, "report", "tune"),
                    "report.tune",
                    format!("\"{t}\" is not an axis or a [random] field"),
                ));
            }
        }
        let spec = Spec {
            path: path.to_path_buf(),
            text: text.to_string(),
            base,
            axes,
            random,
            report,
        };
        let n = spec.case_count_checked();
        if n > MAX_CASES {
            return Err(err(
                None,
                "axes",
                format!("{n} cases, more than the {MAX_CASES} a sweep may hold"),
            ));
        }
        Ok(spec)
    }

    /// Grid points × random draws, saturating.
    fn case_count_checked(&self) -> u64 {
        let grid = self
            .axes
            .iter()
            .fold(1u64, |n, a| n.saturating_mul(a.values.len()));
        grid.saturating_mul(self.random.as_ref().map_or(1, |r| r.n))
    }

    /// The file name shown in messages.
    pub fn file(&self) -> String {
        self.path.display().to_string()
    }

    /// Every swept field, axes first then `[random]`'s, in file order: the columns of the
    /// table after the case id.
    pub fn fields(&self) -> Vec<String> {
        let mut out: Vec<String> = self.axes.iter().map(|a| a.field.clone()).collect();
        if let Some(r) = &self.random {
            out.extend(r.fields.iter().map(|f| f.field.clone()));
        }
        out
    }
}

type ErrFn<'a> = dyn Fn(Option<usize>, &str, String) -> SweepError + 'a;

/// A table's entries in file order (the parser's map is sorted by key).
fn ordered<'a, 'i>(
    t: &'a DeTable<'i>,
) -> Vec<(
    &'a toml::Spanned<toml::de::DeString<'i>>,
    &'a toml::Spanned<DeValue<'i>>,
)> {
    let mut v: Vec<_> = t.iter().collect();
    v.sort_by_key(|(k, _)| k.span().start);
    v
}

fn parse_axes(text: &str, t: &DeTable<'_>, err: &ErrFn<'_>) -> Result<Vec<Axis>, SweepError> {
    let mut axes = Vec::new();
    for (key, value) in ordered(t) {
        let field = key.get_ref().to_string();
        let shown = format!("axes.\"{field}\"");
        let line = line_of(text, key.span().start);
        let values = match value.get_ref() {
            DeValue::Array(a) => {
                if a.is_empty() {
                    return Err(err(Some(line), &shown, "has no values".into()));
                }
                let mut values = Vec::new();
                let mut lines = Vec::new();
                for e in a.iter() {
                    values.push(to_value(text, e));
                    lines.push(line_of(text, e.span().start));
                }
                Values::List { values, lines }
            }
            DeValue::Table(g) => generated(text, g, &shown, line, err)?,
            _ => return Err(err(
                Some(line),
                &shown,
                "must be a list of values, { range = [a, b] } or { from = a, to = b, steps = n }"
                    .into(),
            )),
        };
        axes.push(Axis { field, values });
    }
    Ok(axes)
}

/// `{ range = [a, b] }` (integers a..=b) or `{ from, to, steps }` (floats, both ends).
fn generated(
    text: &str,
    g: &DeTable<'_>,
    shown: &str,
    line: usize,
    err: &ErrFn<'_>,
) -> Result<Values, SweepError> {
    let get = |k: &str| {
        g.iter()
            .find(|(key, _)| key.get_ref().as_ref() == k)
            .map(|(_, v)| to_value(text, v))
    };
    let keys: Vec<String> = ordered(g)
        .iter()
        .map(|(k, _)| k.get_ref().to_string())
        .collect();
    if keys == ["range"] {
        let r = get("range").expect("present");
        let (a, b) = match r.as_array().map(|a| a.as_slice()) {
            Some([toml::Value::Integer(a), toml::Value::Integer(b)]) => (*a, *b),
            _ => {
                return Err(err(
                    Some(line),
                    &format!("{shown}.range"),
                    "must be two integers [first, last]".into(),
                ))
            }
        };
        if b < a {
            return Err(err(
                Some(line),
                &format!("{shown}.range"),
                format!("last ({b}) is below first ({a})"),
            ));
        }
        // In i128: `b - a` of two i64 overflows i64 (`[i64::MIN, i64::MAX]`).
        let count = i128::from(b) - i128::from(a) + 1;
        if count > i128::from(MAX_CASES) {
            return Err(err(
                Some(line),
                &format!("{shown}.range"),
                format!("{count} values, more than a sweep may hold ({MAX_CASES})"),
            ));
        }
        return Ok(Values::Range {
            first: a,
            count: count as u64,
            line,
        });
    }
    let mut sorted = keys.clone();
    sorted.sort();
    if sorted == ["from", "steps", "to"] {
        let num = |k: &str| match get(k) {
            Some(toml::Value::Float(x)) if x.is_finite() => Ok(x),
            Some(toml::Value::Integer(i)) => Ok(i as f64),
            _ => Err(err(
                Some(line),
                &format!("{shown}.{k}"),
                "must be a finite number".into(),
            )),
        };
        let (from, to) = (num("from")?, num("to")?);
        let steps = match get("steps") {
            Some(toml::Value::Integer(n)) if n >= 2 && (n as u64) <= MAX_CASES => n as usize,
            Some(toml::Value::Integer(1)) if from == to => 1,
            _ => {
                return Err(err(
                    Some(line),
                    &format!("{shown}.steps"),
                    "must be an integer of at least 2 (both ends are values)".into(),
                ))
            }
        };
        return Ok(Values::Steps {
            from,
            to,
            steps: steps as u64,
            line,
        });
    }
    Err(err(
        Some(line),
        shown,
        format!(
            "unknown generator {{ {} }}; expected {{ range = [a, b] }} or {{ from = a, to = b, steps = n }}",
            keys.join(", ")
        ),
    ))
}

fn parse_random(text: &str, t: &DeTable<'_>, err: &ErrFn<'_>) -> Result<Random, SweepError> {
    let mut n = None;
    let mut seed = 0u64;
    let mut fields = Vec::new();
    for (key, value) in ordered(t) {
        let name = key.get_ref().to_string();
        let line = line_of(text, key.span().start);
        let v = to_value(text, value);
        match name.as_str() {
            "n" => match v {
                toml::Value::Integer(i) if i >= 1 && (i as u64) <= MAX_CASES => n = Some(i as u64),
                _ => {
                    return Err(err(
                        Some(line),
                        "random.n",
                        format!("must be an integer from 1 to {MAX_CASES}"),
                    ))
                }
            },
            "seed" => match v {
                toml::Value::Integer(i) if i >= 0 => seed = i as u64,
                _ => {
                    return Err(err(
                        Some(line),
                        "random.seed",
                        "must be a non-negative integer".into(),
                    ))
                }
            },
            _ => {
                let shown = format!("random.\"{name}\"");
                let bad = || {
                    err(
                        Some(line),
                        &shown,
                        "must be { uniform = [low, high] } (low < high, finite)".into(),
                    )
                };
                let toml::Value::Table(tab) = &v else {
                    return Err(bad());
                };
                if tab.len() != 1 {
                    return Err(bad());
                }
                let dist = match tab
                    .get("uniform")
                    .and_then(|u| u.as_array())
                    .map(|a| a.as_slice())
                {
                    Some([toml::Value::Integer(a), toml::Value::Integer(b)]) if a <= b => {
                        Dist::UniformInt(*a, *b)
                    }
                    Some([a, b]) => {
                        let f = |x: &toml::Value| x.as_float().or(x.as_integer().map(|i| i as f64));
                        match (f(a), f(b)) {
                            (Some(a), Some(b)) if a.is_finite() && b.is_finite() && a < b => {
                                Dist::Uniform(a, b)
                            }
                            _ => return Err(bad()),
                        }
                    }
                    _ => return Err(bad()),
                };
                fields.push(RandomField {
                    field: name,
                    dist,
                    line,
                });
            }
        }
    }
    let Some(n) = n else {
        return Err(err(
            line_of_key(text, "random", ""),
            "random.n",
            "missing: how many draws per grid point".into(),
        ));
    };
    if fields.is_empty() {
        return Err(err(
            line_of_key(text, "random", ""),
            "random",
            "draws nothing: add a field, e.g. \"plant.payload_mass\" = { uniform = [0.0, 0.5] }"
                .into(),
        ));
    }
    Ok(Random { n, seed, fields })
}

fn parse_report(text: &str, t: &DeTable<'_>, err: &ErrFn<'_>) -> Result<ReportSpec, SweepError> {
    let mut r = ReportSpec::default();
    for (key, value) in ordered(t) {
        let name = key.get_ref().to_string();
        let line = line_of(text, key.span().start);
        match (name.as_str(), to_value(text, value)) {
            ("metric", toml::Value::String(s)) => {
                r.file_metric = Some((s.clone(), line));
                r.metric = Some(s);
            }
            ("tune", toml::Value::Array(a)) if a.iter().all(|v| v.is_str()) => {
                r.tune = a
                    .iter()
                    .filter_map(|v| v.as_str().map(String::from))
                    .collect()
            }
            ("metric", _) => {
                return Err(err(
                    Some(line),
                    "report.metric",
                    "must be a column name (a string)".into(),
                ))
            }
            ("tune", _) => {
                return Err(err(
                    Some(line),
                    "report.tune",
                    "must be a list of swept fields".into(),
                ))
            }
            _ => {
                return Err(err(
                    Some(line),
                    &format!("report.{name}"),
                    "unknown field; known: report.metric, report.tune".into(),
                ))
            }
        }
    }
    Ok(r)
}

/// The value of a parsed node, through the text it spans (the span parses on its own).
fn to_value(text: &str, v: &toml::Spanned<DeValue<'_>>) -> toml::Value {
    let src = &text[v.span()];
    let wrapped = format!("v = {src}");
    match toml::from_str::<toml::Table>(&wrapped) {
        Ok(mut t) => t.remove("v").expect("key v was just parsed"),
        // A value spanning a `[table]` body does not parse inline; convert it node by node.
        Err(_) => match v.get_ref() {
            DeValue::Table(t) => toml::Value::Table(
                t.iter()
                    .map(|(k, v)| (k.get_ref().to_string(), to_value(text, v)))
                    .collect(),
            ),
            DeValue::Array(a) => toml::Value::Array(a.iter().map(|e| to_value(text, e)).collect()),
            _ => toml::Value::String(src.to_string()),
        },
    }
}

/// 1-based line of byte offset `pos`.
pub(crate) fn line_of(text: &str, pos: usize) -> usize {
    text[..pos.min(text.len())]
        .bytes()
        .filter(|b| *b == b'\n')
        .count()
        + 1
}

/// Line of `[section]`'s key `key` (or of the section when `key` is empty).
fn line_of_key(text: &str, section: &str, key: &str) -> Option<usize> {
    let doc = DeTable::parse(text).ok()?;
    let (k, v) = doc
        .get_ref()
        .iter()
        .find(|(k, _)| k.get_ref().as_ref() == section)?;
    if key.is_empty() {
        return Some(line_of(text, k.span().start));
    }
    let DeValue::Table(t) = v.get_ref() else {
        return None;
    };
    let (k, _) = t.iter().find(|(k, _)| k.get_ref().as_ref() == key)?;
    Some(line_of(text, k.span().start))
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}
