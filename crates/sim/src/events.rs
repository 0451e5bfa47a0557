//! Timed events (`[[events]]`, `safetrack run --event`): the live settings of
//! [`LiveSettings`] changed at given times. The scenario's entries are checked and turned
//! into [`TimedEvent`]s once, when the loop is built; a tick applies the due ones by value
//! (no allocation). The GUI records its live changes in the same form
//! ([`changed_keys`]), so an exported run replays.

use nalgebra::Vector3;

use crate::estimator::EstimatorKind;
use crate::live::{all_keys, live_key, LiveKind, LiveSettings, LiveValue, LIVE_KEYS};
use crate::scenario::{ranges, EventSpec, Scenario, ScenarioError};

/// One live setting changed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Change {
    /// [`LIVE_KEYS`]`[i]` takes the value.
    Set(usize, LiveValue),
    /// The plane's offset along its normal (m, + towards the robot); `None`: its keyframes.
    PlaneOffset(Option<f64>),
    /// `[[obstacles]]` entry `index` displaced from its position at t = 0 (m, world).
    ObstacleOffset(usize, Option<Vector3<f64>>),
}

/// The changes due at time `t` (s).
#[derive(Clone, Debug, PartialEq)]
pub struct TimedEvent {
    pub t: f64,
    pub changes: Vec<Change>,
}

/// The value of an offset that hands the obstacle back to its keyframes.
pub const SCRIPTED: &str = "scripted";

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// `value` for `key` as a change; `obstacles` are the `[[obstacles]]` names in order.
/// The error is the problem alone (the caller locates it).
pub fn parse_change(key: &str, value: &toml::Value, obstacles: &[&str]) -> Result<Change, String> {
    let finite = |unit: &str| -> Result<f64, String> {
        match number(value) {
            Some(x) if x.is_finite() => Ok(x),
            Some(x) => Err(format!(
                "\"{key}\" is {x}, must be a finite number ({unit})"
            )),
            None => Err(format!("\"{key}\" must be a number ({unit}), got {value}")),
        }
    };
    let scripted = value.as_str() == Some(SCRIPTED);
    if let Some(i) = live_key(key) {
        let k = &LIVE_KEYS[i];
        let v = match k.kind {
            LiveKind::Switch => match value.as_bool() {
                Some(b) => LiveValue::Switch(b),
                None => return Err(format!("\"{key}\" must be true or false, got {value}")),
            },
            LiveKind::Number => LiveValue::Number(finite(k.unit)?),
            LiveKind::Estimator => match value.clone().try_into::<EstimatorKind>() {
                Ok(e) => LiveValue::Estimator(e),
                Err(_) => {
                    return Err(format!(
                        "\"{key}\" must be \"seed\" or \"momentum\", got {value}"
                    ))
                }
            },
        };
        return Ok(Change::Set(i, v));
    }
    Ok(match key {
        "obstacle.offset" if scripted => Change::PlaneOffset(None),
        "obstacle.offset" => {
            let x = finite("m")?;
            ranges::coordinate(x).map_err(|m| format!("\"{key}\" {m}"))?;
            Change::PlaneOffset(Some(x))
        }
        _ => {
            let name = key
                .strip_prefix("obstacles.")
                .and_then(|k| k.strip_suffix(".offset"));
            let Some(name) = name else {
                return Err(format!(
                    "unknown key \"{key}\"; known: {}",
                    all_keys().collect::<Vec<_>>().join(", ")
                ));
            };
            let Some(index) = obstacles.iter().position(|o| *o == name) else {
                let known = if obstacles.is_empty() {
                    "the scenario has no [[obstacles]]".to_string()
                } else {
                    format!("the [[obstacles]] are {}", obstacles.join(", "))
                };
                return Err(format!("\"{key}\": no obstacle \"{name}\"; {known}"));
            };
            if scripted {
                return Ok(Change::ObstacleOffset(index, None));
            }
            let v: Option<Vec<f64>> = value
                .as_array()
                .filter(|a| a.len() == 3)
                .and_then(|a| a.iter().map(number).collect());
            match v {
                Some(v) if v.iter().all(|x| x.is_finite()) => {
                    ranges::position(&v).map_err(|m| format!("\"{key}\" {m}"))?;
                    Change::ObstacleOffset(index, Some(Vector3::new(v[0], v[1], v[2])))
                }
                _ => {
                    return Err(format!(
                        "\"{key}\" must be [x, y, z] (m, finite) or \"{SCRIPTED}\", got {value}"
                    ))
                }
            }
        }
    })
}

impl Change {
    /// [`LIVE_KEYS`]' `key` set to `value`; `key` must be one of the table's (a caller's
    /// constant, not a user's input: that goes through [`parse_change`]).
    pub fn set(key: &str, value: LiveValue) -> Change {
        let i = live_key(key).unwrap_or_else(|| panic!("{key} is not in LIVE_KEYS"));
        Change::Set(i, value)
    }

    /// The settings after this change.
    pub fn apply_to(&self, s: &mut LiveSettings) {
        match *self {
            Change::Set(i, v) => (LIVE_KEYS[i].set)(&mut s.scalars, v),
            Change::PlaneOffset(o) => s.plane_offset = o,
            Change::ObstacleOffset(i, o) => {
                if let Some(slot) = s.obstacle_offsets.get_mut(i) {
                    *slot = o;
                }
            }
        }
    }
}

impl Scenario {
    /// The `[[events]]` checked and in the loop's form: times within `[0, duration]` and in
    /// order, known keys of the right type, and gains and thresholds that stay valid as the
    /// events apply one after the other from the scenario's values. Errors name the entry.
    pub fn timed_events(&self) -> Result<Vec<TimedEvent>, ScenarioError> {
        let names: Vec<&str> = self.obstacles.iter().map(|o| o.name.as_str()).collect();
        let mut settings = LiveSettings::of_scenario(self);
        let duration = self.simulation.duration;
        let mut out = Vec::with_capacity(self.events.len());
        let mut t_prev = 0.0;
        for (i, e) in self.events.iter().enumerate() {
            let at = |f: &str, m: String| self.error_at(&format!("events[{i}].{f}"), m);
            if !e.t.is_finite() || e.t < 0.0 || e.t > duration {
                return Err(at(
                    "t",
                    format!(
                        "is {} s, must be within [0, {duration}] (simulation.duration)",
                        e.t
                    ),
                ));
            }
            if e.t < t_prev {
                return Err(at(
                    "t",
                    format!("events must be in time order ({} s after {t_prev} s)", e.t),
                ));
            }
            t_prev = e.t;
            if e.set.is_empty() {
                return Err(at("set", "is empty; give at least one setting".into()));
            }
            let mut changes = Vec::with_capacity(e.set.len());
            for (key, value) in &e.set {
                let c = parse_change(key, value, &names).map_err(|m| at("set", m))?;
                c.apply_to(&mut settings);
                changes.push(c);
            }
            control::params::check_gains(settings.natural_frequency, settings.damping_ratio)
                .and(control::params::check_thresholds(
                    settings.tau_low,
                    settings.tau_stop,
                ))
                .map_err(|err| {
                    at(
                        "set",
                        format!("after this event {}: {}", err.param(), err.problem()),
                    )
                })?;
            out.push(TimedEvent { t: e.t, changes });
        }
        Ok(out)
    }

    /// Adds one event from the command line, `T:KEY=VALUE` (e.g.
    /// `2.3:scaling.enabled=false`; VALUE is TOML, a bare word a string), after the events
    /// at or before T. Checked at once; an error names the argument.
    pub fn add_event_arg(&mut self, arg: &str) -> Result<(), ScenarioError> {
        let err = |m: String| ScenarioError {
            source_name: format!("--event {}", crate::scenario::shown_arg(arg)),
            line: None,
            field: String::new(),
            message: m,
        };
        let parsed = arg.split_once(':').and_then(|(t, rest)| {
            let (k, v) = rest.split_once('=')?;
            Some((t.trim(), k.trim(), v.trim()))
        });
        let Some((t, key, value)) = parsed else {
            return Err(err(
                "expected T:KEY=VALUE, e.g. 2.3:scaling.enabled=false".into()
            ));
        };
        let t: f64 = t
            .parse()
            .map_err(|_| err(format!("the time \"{t}\" is not a number (s)")))?;
        let value = crate::scenario::parse_set_value(value).map_err(err)?;
        let names: Vec<&str> = self.obstacles.iter().map(|o| o.name.as_str()).collect();
        parse_change(key, &value, &names).map_err(err)?;
        let duration = self.simulation.duration;
        if !t.is_finite() || !(0.0..=duration).contains(&t) {
            return Err(err(format!(
                "the time {t} s is outside [0, {duration}] (simulation.duration)"
            )));
        }
        let mut set = toml::Table::new();
        set.insert(key.to_string(), value);
        let at = self.events.partition_point(|e| e.t <= t);
        self.events.insert(at, EventSpec { t, set });
        self.timed_events().map(|_| ()).map_err(|e| err(e.message))
    }
}

fn offset_value(o: Option<f64>) -> toml::Value {
    match o {
        Some(x) => toml::Value::Float(x),
        None => toml::Value::String(SCRIPTED.into()),
    }
}

fn offset3_value(o: Option<Vector3<f64>>) -> toml::Value {
    match o {
        Some(v) => toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect()),
        None => toml::Value::String(SCRIPTED.into()),
    }
}

/// The event keys whose values differ from `old` to `new`, with the new values: what the
/// GUI records for a live change. `obstacles` are the `[[obstacles]]` names in order.
pub fn changed_keys(old: &LiveSettings, new: &LiveSettings, obstacles: &[String]) -> toml::Table {
    let mut set = toml::Table::new();
    let mut put = |k: &str, v: toml::Value| {
        set.insert(k.to_string(), v);
    };
    for k in &LIVE_KEYS {
        let (a, b) = ((k.get)(&old.scalars), (k.get)(&new.scalars));
        if a != b {
            put(k.key, b.toml());
        }
    }
    if old.plane_offset != new.plane_offset {
        put("obstacle.offset", offset_value(new.plane_offset));
    }
    for (i, name) in obstacles.iter().enumerate() {
        let (a, b) = (
            old.obstacle_offsets.get(i).copied().flatten(),
            new.obstacle_offsets.get(i).copied().flatten(),
        );
        if a != b {
            put(&format!("obstacles.{name}.offset"), offset3_value(b));
        }
    }
    set
}

/// `base` with its body's settings replaced by `s` (scaling switch, gains, thresholds,
/// estimator) and `s`'s offsets as events at t = 0 ahead of the scenario's: a run started
/// with these live settings (what a GUI reset keeps), as a scenario.
pub fn scenario_with_settings(base: &Scenario, s: &LiveSettings) -> Scenario {
    let mut sc = base.clone();
    for k in &LIVE_KEYS {
        (k.put)(&mut sc, (k.get)(&s.scalars));
    }
    let start = LiveSettings::of_scenario(&sc);
    let names: Vec<String> = sc.obstacles.iter().map(|o| o.name.clone()).collect();
    let set = changed_keys(&start, s, &names);
    if !set.is_empty() {
        sc.events.insert(0, EventSpec { t: 0.0, set });
    }
    sc
}

#[cfg(test)]
mod tests {
    use super::*;

    fn events(text: &str) -> Result<Vec<TimedEvent>, ScenarioError> {
        Scenario::from_toml_str(text, "ev.toml")
            .unwrap()
            .timed_events()
    }

    #[test]
    fn events_parse_into_changes() {
        let e = events(
            "[[events]]\nt = 2.3\nset = { \"scaling.enabled\" = false, \"controller.natural_frequency\" = 12 }\n\
             [[events]]\nt = 3\nset = { \"obstacle.offset\" = 0.01, \"scaling.estimator\" = \"momentum\" }\n\
             [[events]]\nt = 4\nset = { \"obstacle.offset\" = \"scripted\" }\n",
        )
        .unwrap();
        assert_eq!(e.len(), 3);
        assert_eq!(e[0].t, 2.3);
        let set = |key: &str, v: LiveValue| Change::Set(live_key(key).unwrap(), v);
        assert!(e[0]
            .changes
            .contains(&set("scaling.enabled", LiveValue::Switch(false))));
        assert!(e[0].changes.contains(&set(
            "controller.natural_frequency",
            LiveValue::Number(12.0)
        )));
        assert!(e[1].changes.contains(&Change::PlaneOffset(Some(0.01))));
        assert!(e[1].changes.contains(&set(
            "scaling.estimator",
            LiveValue::Estimator(EstimatorKind::Momentum)
        )));
        assert_eq!(e[2].changes, vec![Change::PlaneOffset(None)]);
    }

    #[test]
    fn bad_events_get_one_located_line() {
        for (text, line, field, needle) in [
            (
                "[[events]]\nt = 1.0\nset = { \"scaling.enable\" = false }\n",
                3,
                "events[0].set",
                "unknown key \"scaling.enable\"",
            ),
            (
                "[[events]]\nt = 1.0\nset = { \"scaling.enabled\" = 3 }\n",
                3,
                "events[0].set",
                "true or false",
            ),
            (
                "[[events]]\nt = -1.0\nset = { \"scaling.enabled\" = false }\n",
                2,
                "events[0].t",
                "within [0, 5]",
            ),
            (
                "[[events]]\nt = 9.0\nset = { \"scaling.enabled\" = false }\n",
                2,
                "events[0].t",
                "within [0, 5]",
            ),
            (
                "[[events]]\nt = 2.0\nset = { \"scaling.enabled\" = false }\n\
                 [[events]]\nt = 1.0\nset = { \"scaling.enabled\" = true }\n",
                5,
                "events[1].t",
                "time order",
            ),
            (
                "[[events]]\nt = 2.0\nset = { \"scaling.tau_low\" = 7 }\n",
                3,
                "events[0].set",
                "tau_stop",
            ),
            (
                "[[events]]\nt = 2.0\nset = { \"obstacle.offset\" = 1e200 }\n",
                3,
                "events[0].set",
                "\"obstacle.offset\" is 1e200 m, must be finite and within ±1e3 m",
            ),
            (
                "[[events]]\nt = 2.0\nset = { \"obstacles.box.offset\" = [0, 0, 0] }\n",
                3,
                "events[0].set",
                "no obstacle \"box\"",
            ),
        ] {
            let e = events(text).unwrap_err();
            let shown = e.to_string();
            assert_eq!((e.line, e.field.as_str()), (Some(line), field), "{shown}");
            assert!(shown.contains(needle), "{shown}");
            assert!(!shown.contains('\n'), "{shown}");
        }
    }

    #[test]
    fn command_line_events_insert_in_time_order() {
        let mut sc = Scenario::seed();
        sc.add_event_arg("3:scaling.enabled=false").unwrap();
        sc.add_event_arg("1.5:controller.natural_frequency=12")
            .unwrap();
        sc.add_event_arg("2:scaling.estimator=momentum").unwrap();
        let t: Vec<f64> = sc.events.iter().map(|e| e.t).collect();
        assert_eq!(t, vec![1.5, 2.0, 3.0]);
        for (arg, needle) in [
            ("scaling.enabled=false", "T:KEY=VALUE"),
            ("x:scaling.enabled=false", "not a number"),
            ("7:scaling.enabled=false", "outside [0, 5]"),
            ("1:scaling.enabld=false", "unknown key"),
        ] {
            let e = sc.add_event_arg(arg).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--event {arg}")), "{e}");
            assert!(e.contains(needle), "{arg}: {e}");
        }
        // A line break would end the value there and drop the rest (issue 22).
        let e = sc
            .add_event_arg("1:scaling.tau_low=2\nscaling.tau_stop=3")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--event 1:scaling.tau_low=2\\nscaling"),
            "{e}"
        );
        assert!(
            e.contains("VALUE holds a line break") && !e.contains('\n'),
            "{e:?}"
        );
        assert_eq!(sc.events.len(), 3);
    }

    #[test]
    fn recorded_changes_parse_back_to_the_same_settings() {
        let mut sc = Scenario::seed();
        sc.obstacles = Scenario::from_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/forearm.toml"
        ))
        .unwrap()
        .obstacles;
        let old = LiveSettings::of_scenario(&sc);
        let mut new = old.clone();
        new.scaling_enabled = false;
        new.tau_stop = 8.0;
        new.estimator = EstimatorKind::Momentum;
        new.plane_offset = Some(-0.02);
        new.obstacle_offsets[0] = Some(Vector3::new(0.0, 0.01, -0.02));
        let names: Vec<String> = sc.obstacles.iter().map(|o| o.name.clone()).collect();
        let set = changed_keys(&old, &new, &names);
        assert_eq!(set.len(), 5, "{set:?}");
        sc.events = vec![EventSpec { t: 1.0, set }];
        let mut replayed = old.clone();
        for c in &sc.timed_events().unwrap()[0].changes {
            c.apply_to(&mut replayed);
        }
        assert_eq!(replayed, new);
    }
}
