//! `approach_speed`: for each body-region obstacle, the speed at which the robot's nearest
//! point closes on it, against the permissible speed at contact (the ISO/TS 15066 two-body
//! limit `v_max = F_T / √(μ k)`) and the braking curve's allowed speed at the current gap.
//! Drawn from the `[pfl]` columns of the log (`sim::log::PFL_COLUMNS`), so only for logs
//! that have them; their `NaN` while no link is within `pfl.reach` (and an infinite
//! permissible speed, where no joint moves the point towards the obstacle) leave gaps.

use plotters::style::RGBColor;

use super::lines::{overlay_dash, overlay_width, DASHES};
use super::{palette, xy, Panel, Run, Series};
use crate::Trace;

/// The log's column prefixes (m/s), each followed by `_OBSTACLE`.
const SPEED: &str = "pfl_speed_";
const PERMISSIBLE: &str = "pfl_permissible_";
const ALLOWED: &str = "pfl_allowed_";

/// The body-region obstacles `trace` has an approach speed for, in column order: the
/// suffixes of its `pfl_speed_OBSTACLE` columns.
fn obstacles(trace: &Trace) -> impl Iterator<Item = &str> {
    trace.columns().iter().filter_map(|c| c.strip_prefix(SPEED))
}

/// One panel per obstacle any run has the columns of (none if no run has them), in the
/// order they first appear. Alone, a run's three speeds; overlaid, each run's approach
/// speed in its colour and line (as in every overlay) with its permissible speed a
/// one-pixel line of the same colour and dashes (two runs that coincide, as pfl and
/// pfl + scaling do until the touch, show both). The allowed speed is left to each run's
/// own plot: one more dashed line per run would read as one more overlay run.
pub(super) fn panels(runs: &[Run]) -> Vec<Panel> {
    let mut names: Vec<&str> = Vec::new();
    for r in runs {
        for o in obstacles(r.trace) {
            if !names.contains(&o) {
                names.push(o);
            }
        }
    }
    let t_span = runs
        .iter()
        .filter_map(|r| r.trace.time_span())
        .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)));
    names
        .into_iter()
        .map(|o| {
            let series = match runs {
                [run] => alone(run.trace, o),
                _ => overlaid(runs, o),
            };
            // A body region no link came within reach of leaves an empty panel: say so.
            let reached = series.iter().any(|s| !s.points.is_empty());
            let title = if reached {
                format!("Approach speed towards {o}")
            } else {
                format!("Approach speed towards {o}: no link within reach")
            };
            Panel {
                title,
                y_label: "speed (m/s)".into(),
                series,
                t_span,
            }
        })
        .collect()
}

fn alone(trace: &Trace, o: &str) -> Vec<Series> {
    let line = |label: &str, color: RGBColor, dashed, column: &str| Series {
        label: label.into(),
        color,
        width: 2,
        dashed,
        points: xy(trace, &format!("{column}{o}")),
    };
    vec![
        line("approach speed", palette(3), None, SPEED),
        line("permissible at contact", palette(0), None, PERMISSIBLE),
        line("allowed at this gap", palette(1), Some(DASHES[0]), ALLOWED),
    ]
}

fn overlaid(runs: &[Run], o: &str) -> Vec<Series> {
    let speed = format!("{SPEED}{o}");
    runs.iter()
        .enumerate()
        // A run without the columns (pfl off) has nothing to show here.
        .filter(|(_, r)| r.trace.columns().contains(&speed))
        .flat_map(|(k, r)| {
            [
                Series {
                    label: format!("approach, {}", r.label),
                    color: palette(k),
                    width: overlay_width(k),
                    dashed: overlay_dash(k),
                    points: xy(r.trace, &speed),
                },
                Series {
                    label: format!("permissible, {}", r.label),
                    color: palette(k),
                    width: 1,
                    dashed: overlay_dash(k),
                    points: xy(r.trace, &format!("{PERMISSIBLE}{o}")),
                },
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim::pfl::PflSample;
    use sim::Log;

    /// A log with `[pfl]` on for body regions `chest` and `lower_arm_2`, 200 rows at 1 ms:
    /// the chest within reach on rows 50..120 and 160..200 (approach speed a ramp with
    /// its largest value, 2.5 m/s, at row 110), `lower_arm_2` never.
    fn pfl_log() -> Log {
        let sim = sim::Simulation::new(&sim::Scenario::seed()).unwrap();
        let mut r = sim.record().clone();
        let names: Vec<String> = (0..r.u.len()).map(|j| format!("j{j}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let mut log = Log::new(&names, 200).with_pfl(&["chest", "lower_arm_2"], true);
        for i in 0..200 {
            r.t = i as f64 * 1e-3;
            let within = (50..120).contains(&i) || (160..200).contains(&i);
            let chest = if within {
                PflSample {
                    gap: 0.5 - i as f64 * 1e-3,
                    approach_speed: if i == 110 { 2.5 } else { i as f64 * 1e-2 },
                    reflected_mass: 4.0,
                    permissible_speed: 1.1,
                    allowed_speed: 1.1 + (0.5 - i as f64 * 1e-3),
                    body: Some(5),
                }
            } else {
                PflSample::NONE
            };
            r.pfl = vec![chest, PflSample::NONE];
            log.record(&r);
        }
        log
    }

    fn finite(v: &[f64]) -> impl Iterator<Item = f64> + '_ {
        v.iter().copied().filter(|x| x.is_finite())
    }

    #[test]
    fn the_columns_are_the_logs() {
        for c in [SPEED, PERMISSIBLE, ALLOWED] {
            let c = c.trim_end_matches('_');
            assert!(sim::log::PFL_COLUMNS.contains(&c), "{c}");
        }
    }

    #[test]
    fn each_panel_holds_its_obstacles_columns_with_their_gaps() {
        let log = pfl_log();
        let trace = Trace::from_log(&log);
        let panels = panels(&[Run {
            label: "",
            trace: &trace,
        }]);
        assert_eq!(panels.len(), 2);
        assert_eq!(panels[0].title, "Approach speed towards chest");
        assert_eq!(
            panels[1].title,
            "Approach speed towards lower_arm_2: no link within reach"
        );
        assert!(panels[1].series.iter().all(|s| s.points.is_empty()));
        let t = |i: usize| i as f64 * 1e-3;
        assert_eq!(panels[0].t_span, Some((0.0, t(199))));
        let chest = &panels[0].series;
        for (s, column) in chest.iter().zip(["speed", "permissible", "allowed"]) {
            let values = log.series(&format!("pfl_{column}_chest"));
            let plotted: Vec<(f64, f64)> = s.points.concat();
            let max = |it: &mut dyn Iterator<Item = f64>| it.fold(f64::MIN, f64::max);
            assert_eq!(
                max(&mut plotted.iter().map(|p| p.1)),
                max(&mut finite(&values)),
                "{column}"
            );
            // Two pieces, over exactly the rows with a value: the gaps are not zeros.
            assert_eq!(s.points.len(), 2, "{column}");
            assert_eq!(plotted.len(), finite(&values).count(), "{column}");
            assert_eq!(s.points[0][0].0, t(50));
            assert_eq!(s.points[0].last().unwrap().0, t(119));
            assert_eq!(s.points[1][0].0, t(160));
        }
        assert_eq!(chest[0].points.concat()[60], (t(110), 2.5));
        assert!(chest[0].dashed.is_none() && chest[2].dashed.is_some());
    }

    #[test]
    fn overlays_draw_the_runs_that_have_the_columns() {
        let with = Trace::from_log(&pfl_log());
        let sim = sim::Simulation::new(&sim::Scenario::seed()).unwrap();
        let without = Trace::from_log(sim.log());
        let runs = [
            Run {
                label: "off",
                trace: &without,
            },
            Run {
                label: "pfl",
                trace: &with,
            },
        ];
        let panels = panels(&runs);
        assert_eq!(panels.len(), 2);
        let labels: Vec<&str> = panels[0].series.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(labels, ["approach, pfl", "permissible, pfl"]);
        // The colour of run 1 in every overlay.
        assert_eq!(panels[0].series[0].color, palette(1));
        assert!(super::panels(&runs[..1]).is_empty());
    }
}
