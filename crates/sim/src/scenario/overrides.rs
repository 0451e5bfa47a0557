//! `--set FIELD=VALUE` overrides, and where in the source a field came from: every
//! scenario error names the file and line, or the `--set` that set the field.

use toml::de::{DeTable, DeValue};

use super::{Scenario, ScenarioError, OBSTACLE_FIELDS};

impl Scenario {
    /// Applies one override `FIELD=VALUE`, e.g. `scaling.enabled=false` or
    /// `obstacle.point=[0.8,0,0]`. VALUE is TOML; a bare word is taken as a string
    /// (`scaling.law=linear`), since shells strip quotes.
    pub fn apply_set(&mut self, arg: &str) -> Result<(), ScenarioError> {
        let shown = shown(arg);
        let err = |field: &str, message: String| ScenarioError {
            source_name: format!("--set {shown}"),
            line: None,
            field: self::shown(field),
            message: escape_controls(&message),
        };
        let Some((field, value)) = arg.split_once('=') else {
            return Err(err(
                "",
                "expected FIELD=VALUE, e.g. scaling.enabled=false".into(),
            ));
        };
        let field = field.trim();
        let value = value.trim();
        let parsed = parse_set_value(value).map_err(|m| err(field, m))?;
        let mut root = toml::Table::try_from(&*self).expect("a scenario always serialises");
        if field.starts_with("obstacles.") || field.starts_with("obstacles[") {
            let (index, key) = self.obstacle_field(field).map_err(|m| err(field, m))?;
            let Some(toml::Value::Array(list)) = root.get_mut("obstacles") else {
                unreachable!("obstacle_field found entry {index}")
            };
            let Some(toml::Value::Table(entry)) = list.get_mut(index) else {
                unreachable!("every [[obstacles]] entry serialises as a table")
            };
            entry.insert(key.to_string(), parsed);
            // Recorded by index, as validation names the field (`obstacles[0].radius`).
            return self.replace_from(root, &format!("obstacles[{index}].{key}"), field, &shown);
        }
        let parts: Vec<&str> = field.split('.').collect();
        let unknown = |table: &toml::Table, depth: usize| {
            let prefix = parts[..depth].join(".");
            let known = table
                .keys()
                .map(|k| {
                    if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    }
                })
                .collect::<Vec<_>>()
                .join(", ");
            err(field, format!("unknown field; known: {known}"))
        };
        let mut table = &mut root;
        let (last, sections) = parts.split_last().expect("split yields one part");
        for (depth, part) in sections.iter().enumerate() {
            if !matches!(table.get(*part), Some(toml::Value::Table(_))) {
                return Err(unknown(table, depth));
            }
            let Some(toml::Value::Table(t)) = table.get_mut(*part) else {
                unreachable!("checked just above")
            };
            table = t;
        }
        match table.get_mut(*last) {
            Some(slot) if slot.is_table() => {
                return Err(err(field, "is a section; set one of its fields".into()));
            }
            Some(slot) => *slot = parsed,
            None => return Err(unknown(table, sections.len())),
        }
        self.replace_from(root, field, field, &shown)
    }

    /// `self` replaced by the scenario `root` holds, recording the override of `recorded`
    /// (the field as errors name it) by the argument `shown`; a value of the wrong type is
    /// an error of `field` as the user wrote it, and leaves `self` as it was.
    fn replace_from(
        &mut self,
        root: toml::Table,
        recorded: &str,
        field: &str,
        shown: &str,
    ) -> Result<(), ScenarioError> {
        let origin = std::mem::take(&mut self.origin);
        match toml::Value::Table(root).try_into::<Scenario>() {
            Ok(mut sc) => {
                sc.origin = origin;
                sc.origin
                    .overrides
                    .push((recorded.to_string(), shown.to_string()));
                *self = sc;
                Ok(())
            }
            Err(e) => {
                self.origin = origin;
                Err(ScenarioError {
                    source_name: format!("--set {shown}"),
                    line: None,
                    field: self::shown(field),
                    message: escape_controls(&one_line(e.message())),
                })
            }
        }
    }

    /// `obstacles.NAME.FIELD`: the `[[obstacles]]` entry named NAME (a name may hold dots:
    /// the longest name that fits is taken) and its FIELD, one of [`OBSTACLE_FIELDS`]. The
    /// error lists the names or the fields there are.
    fn obstacle_field<'f>(&self, field: &'f str) -> Result<(usize, &'f str), String> {
        let names: Vec<&str> = self.obstacles.iter().map(|o| o.name.as_str()).collect();
        let there_are = || {
            if names.is_empty() {
                "the scenario has no [[obstacles]]".to_string()
            } else {
                format!("the [[obstacles]] are {}", names.join(", "))
            }
        };
        let Some(rest) = field.strip_prefix("obstacles.") else {
            let example = names.first().copied().unwrap_or("NAME");
            return Err(format!(
                "address an obstacle by name, e.g. obstacles.{example}.region; {}",
                there_are()
            ));
        };
        let found = names
            .iter()
            .enumerate()
            .filter(|(_, n)| rest == **n || rest.starts_with(&format!("{n}.")))
            .max_by_key(|(_, n)| n.len());
        let Some((index, name)) = found else {
            let name = rest.split('.').next().unwrap_or(rest);
            return Err(format!("no obstacle \"{name}\"; {}", there_are()));
        };
        let key = rest[name.len()..].trim_start_matches('.');
        let known = OBSTACLE_FIELDS.join(", ");
        if key.is_empty() {
            return Err(format!(
                "is the obstacle \"{name}\"; set one of its fields: {known}"
            ));
        }
        if key == "offset" {
            return Err(format!(
                "the offset is a live setting, not a field: use --event \
                 T:obstacles.{name}.offset=[x, y, z] or an [[events]] entry"
            ));
        }
        if !OBSTACLE_FIELDS.contains(&key) {
            return Err(format!(
                "obstacle \"{name}\" has no field \"{key}\"; known: {known}"
            ));
        }
        Ok((index, key))
    }

    /// An error about `field`, located in the file (line) or in the `--set` that set it.
    pub fn error_at(&self, field: &str, message: impl Into<String>) -> ScenarioError {
        let message = message.into();
        // The override of this field or of a section or list holding it.
        let holds = |f: &str| {
            field == f
                || field
                    .strip_prefix(f)
                    .is_some_and(|rest| rest.starts_with(['.', '[']))
        };
        if let Some((_, arg)) = self.origin.overrides.iter().rev().find(|(f, _)| holds(f)) {
            return ScenarioError {
                source_name: format!("--set {arg}"),
                line: None,
                field: field.to_string(),
                message,
            };
        }
        let line = self
            .origin
            .text
            .as_deref()
            .and_then(|text| line_of_field(text, field));
        ScenarioError {
            source_name: self.origin.name.clone(),
            line,
            field: field.to_string(),
            message,
        }
    }
}

/// A `--set` or `--event` VALUE: TOML, or a bare word taken as a string
/// (`scaling.law=linear`), since shells strip quotes.
pub(crate) fn parse_set_value(value: &str) -> Result<toml::Value, String> {
    // `v = 5\nscaling.tau_low = 1` parses as two keys, of which only `v` is kept: what
    // follows a line break would vanish without a word.
    if value.contains(['\n', '\r']) {
        return Err("VALUE holds a line break; give one value on one line \
                    (what follows the break would be lost)"
            .into());
    }
    match toml::from_str::<toml::Table>(&format!("v = {value}")) {
        Ok(mut t) => Ok(t.remove("v").expect("key v was just parsed")),
        Err(e) => {
            let bare = !value.is_empty()
                && value
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_-:/.".contains(c));
            if bare {
                Ok(toml::Value::String(value.to_string()))
            } else {
                Err(format!("VALUE is not TOML: {}", one_line(e.message())))
            }
        }
    }
}

/// An argument as an error message shows it: on one line (control characters escaped) and
/// at most 60 characters, so a pasted file or a stray newline cannot flood or split it.
pub(crate) fn shown(arg: &str) -> String {
    const MAX: usize = 60;
    let escaped = escape_controls(arg);
    if escaped.chars().count() <= MAX {
        escaped
    } else {
        let cut: String = escaped.chars().take(MAX).collect();
        format!("{cut}…")
    }
}

/// Control characters (newlines, escapes) written as `\n`, `\u{1b}`; the rest as is.
pub(super) fn escape_controls(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out
}

pub(super) fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// 1-based line of byte offset `pos`.
pub(super) fn line_of(text: &str, pos: usize) -> usize {
    text[..pos.min(text.len())]
        .bytes()
        .filter(|b| *b == b'\n')
        .count()
        + 1
}

/// Dotted path of the innermost key whose key or value contains byte offset `pos`.
pub(super) fn field_at(text: &str, pos: usize) -> Option<String> {
    let doc = DeTable::parse(text).ok()?;
    find_in_table(doc.get_ref(), pos)
}

fn find_in_table(table: &DeTable<'_>, pos: usize) -> Option<String> {
    // A table opened by a `[header]` has a value span covering only the header, so every
    // entry is searched, not only the ones whose span contains `pos`.
    for (k, v) in table.iter() {
        let here = k.span().contains(&pos) || v.span().contains(&pos);
        if let Some(inner) = find_in_value(v.get_ref(), pos) {
            return Some(format!("{}{inner}", k.get_ref()));
        }
        if here {
            return Some(k.get_ref().to_string());
        }
    }
    None
}

/// The rest of the path (`.key` or `[i]...`) inside a value, if `pos` is inside it.
fn find_in_value(value: &DeValue<'_>, pos: usize) -> Option<String> {
    match value {
        DeValue::Table(t) => find_in_table(t, pos).map(|p| format!(".{p}")),
        DeValue::Array(a) => {
            a.iter()
                .enumerate()
                .find_map(|(i, e)| match find_in_value(e.get_ref(), pos) {
                    Some(inner) => Some(format!("[{i}]{inner}")),
                    None if e.span().contains(&pos) => Some(format!("[{i}]")),
                    None => None,
                })
        }
        _ => None,
    }
}

/// Line of the key of `field` (dotted, with `[i]` indices) in `text`, if present.
fn line_of_field(text: &str, field: &str) -> Option<usize> {
    let doc = DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let parts: Vec<&str> = field.split('.').collect();
    let mut line = None;
    for (n, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((name, rest)) => (name, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (*part, None),
        };
        let (k, v) = table.iter().find(|(k, _)| k.get_ref() == name)?;
        line = Some(line_of(text, k.span().start));
        let mut value = v;
        if let (Some(i), DeValue::Array(a)) = (index, v.get_ref()) {
            value = a.get(i)?;
            line = Some(line_of(text, value.span().start));
        }
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            _ if n + 1 < parts.len() => return line,
            _ => {}
        }
    }
    line
}

#[cfg(test)]
mod tests {
    use crate::scenario::*;

    #[test]
    fn set_overrides_in_toml_syntax() {
        let mut sc = Scenario::seed();
        sc.apply_set("scaling.enabled=false").unwrap();
        sc.apply_set("obstacle.point=[0.8,0,0]").unwrap();
        sc.apply_set("scaling.law=linear").unwrap();
        sc.apply_set("scaling.estimator=\"momentum\"").unwrap();
        sc.apply_set("simulation.duration = 2").unwrap();
        sc.apply_set("obstacle.keyframes=[{t=1.0, point=[0.7,0,0]}]")
            .unwrap();
        assert!(!sc.scaling.enabled);
        assert_eq!(sc.obstacle.point, [0.8, 0.0, 0.0]);
        assert_eq!(sc.scaling.estimator, EstimatorKind::Momentum);
        assert_eq!(sc.simulation.duration, 2.0);
        assert_eq!(sc.obstacle.keyframes.len(), 1);
        assert_eq!(sc.source_name(), "builtin:seed");
    }

    #[test]
    fn set_errors_name_the_argument() {
        let mut sc = Scenario::seed();
        let before = sc.clone();
        for (arg, needle) in [
            ("scaling.tau_lo=1", "unknown field"),
            ("scalin.tau_low=1", "unknown field"),
            ("scaling.tau_low=[1,", "not TOML"),
            ("scaling.enabled=3", "invalid type"),
            ("obstacle.point=[1,2]", "length"),
            ("scaling", "FIELD=VALUE"),
            ("scaling=1", "section"),
        ] {
            let e = sc.apply_set(arg).unwrap_err();
            assert!(e.to_string().starts_with(&format!("--set {arg}")), "{e}");
            assert!(e.to_string().contains(needle), "{arg}: {e}");
            assert!(!e.to_string().contains('\n'));
        }
        assert_eq!(sc, before);
        sc.apply_set("scaling.tau_stop=1").unwrap();
        let e = sc.validate().unwrap_err();
        assert_eq!(e.source_name, "--set scaling.tau_stop=1");
        assert_eq!(e.field, "scaling.tau_stop");
    }

    /// Found by the scenario fuzz target: a `--set` holding a newline split the message.
    #[test]
    fn a_set_with_control_characters_or_a_huge_value_stays_one_short_line() {
        let mut sc = Scenario::seed();
        for arg in [
            "sau_low = 1.0\n",
            "obstacle.po]\ntau_low = 1.0\n=0",
            "scaling.tau_low=\"\u{1b}[2J\"\n",
            &"x".repeat(100_000),
        ] {
            let e = sc.apply_set(arg).unwrap_err().to_string();
            assert!(!e.contains('\n') && !e.contains('\u{1b}'), "{e:?}");
            assert!(e.len() < 400, "{} bytes", e.len());
        }
    }

    /// Found by the hostile-input campaign (issue 22): the TOML parse of `v = VALUE` kept
    /// `v` and dropped every key after a line break.
    #[test]
    fn a_line_break_in_a_value_is_refused_not_cut() {
        let mut sc = Scenario::seed();
        let before = sc.clone();
        for arg in [
            "scaling.tau_stop=9\nscaling.tau_low=1",
            "scaling.tau_stop=9\r\nscaling.tau_low=1",
        ] {
            let e = sc.apply_set(arg).unwrap_err().to_string();
            assert!(e.starts_with("--set scaling.tau_stop=9\\"), "{e}");
            assert!(
                e.contains("scaling.tau_stop: VALUE holds a line break"),
                "{e}"
            );
            assert!(!e.contains('\n'), "{e:?}");
        }
        assert_eq!(sc, before);
    }

    /// Found by the scenario fuzz target in CI: a frame name holding a newline (a TOML
    /// escape) was quoted raw in the validation error.
    #[test]
    fn values_quoted_in_any_error_stay_on_one_line() {
        let sc = Scenario::from_toml_str("[contact]\nframe = \"right_h\\nd\"\n", "x.toml").unwrap();
        let e = sc
            .validate_for_model(7, &["right_hand"])
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\n'), "{e:?}");
        assert!(e.contains("right_h\\nd"), "{e}");
    }

    fn forearm() -> Scenario {
        Scenario::from_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/forearm.toml"
        ))
        .unwrap()
    }

    #[test]
    fn obstacles_are_set_by_name() {
        let mut sc = forearm();
        sc.apply_set("obstacles.forearm.position=[0.5, 0.1, 0.6]")
            .unwrap();
        sc.apply_set("obstacles.forearm.region=hands_fingers")
            .unwrap();
        sc.apply_set("obstacles.forearm.radius=0.05").unwrap();
        // An optional field left out of the file (not serialised) is settable too.
        sc.apply_set("obstacles.forearm.stiffness=5e4").unwrap();
        let o = &sc.obstacles[0];
        assert_eq!(o.position, [0.5, 0.1, 0.6]);
        assert_eq!(o.region, Region::HandsFingers);
        assert_eq!(o.radius, 0.05);
        assert_eq!(o.stiffness, Some(5e4));
        // A name holding dots: the longest name that fits.
        sc.obstacles.push(ObstacleBodySpec {
            name: "forearm.left".into(),
            ..sc.obstacles[0].clone()
        });
        sc.apply_set("obstacles.forearm.left.radius=0.07").unwrap();
        assert_eq!(
            (sc.obstacles[0].radius, sc.obstacles[1].radius),
            (0.05, 0.07)
        );
        // Validation names the entry by index and the --set that gave the value.
        sc.apply_set("obstacles.forearm.radius=1e200").unwrap();
        let e = sc.validate().unwrap_err();
        assert_eq!(e.source_name, "--set obstacles.forearm.radius=1e200");
        assert_eq!(e.field, "obstacles[0].radius");
        assert!(e.message.contains("from 1e-6 to 1e3 m"), "{e}");
    }

    #[test]
    fn unknown_obstacle_names_and_fields_list_what_there_is() {
        let mut sc = forearm();
        let before = sc.clone();
        for (arg, needle) in [
            (
                "obstacles.chest.radius=0.1",
                "no obstacle \"chest\"; the [[obstacles]] are forearm",
            ),
            (
                "obstacles.forearm.radiuss=0.1",
                "obstacle \"forearm\" has no field \"radiuss\"; known: name, shape, radius",
            ),
            ("obstacles.forearm=1", "set one of its fields: name, shape"),
            (
                "obstacles.forearm.offset=[0, 0, 0]",
                "--event T:obstacles.forearm.offset",
            ),
            (
                "obstacles[0].region=chest",
                "by name, e.g. obstacles.forearm.region",
            ),
            ("obstacles.forearm.radius=\"big\"", "invalid type"),
        ] {
            let e = sc.apply_set(arg).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--set {arg}: ")), "{e}");
            assert!(e.contains(needle), "{arg}: {e}");
            assert!(!e.contains('\n'));
        }
        assert_eq!(sc, before);
        let e = Scenario::seed()
            .apply_set("obstacles.forearm.radius=0.1")
            .unwrap_err();
        assert!(
            e.message.contains("the scenario has no [[obstacles]]"),
            "{e}"
        );
    }

    #[test]
    fn round_trips_through_toml() {
        let mut sc = Scenario::seed();
        sc.apply_set("obstacle.keyframes=[{t=1.0, point=[0.7,0,0]}]")
            .unwrap();
        let back = Scenario::from_toml_str(&sc.to_toml_string(), "builtin:seed").unwrap();
        assert_eq!(back.obstacle, sc.obstacle);
        assert_eq!(back.trajectory, sc.trajectory);
    }
}
