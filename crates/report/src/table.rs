//! The comparison table of runs side by side (Markdown, also printed on the terminal).

use sim::Summary;

/// Final joint error below which the task counts as completed (rad): the seed's free
/// motion ends 1e-4 rad from its goal.
pub const TASK_DONE_RAD: f64 = 1e-2;

/// Markdown table comparing runs side by side, one column a run (its label, its summary).
pub fn comparison_table(runs: &[(&str, &Summary)]) -> String {
    let opt = |v: Option<f64>, scale: f64, digits: usize| {
        v.map_or("none".to_string(), |t| format!("{:.*}", digits, t * scale))
    };
    let status = |s: &Summary| match s.diverged_at {
        Some(t) => format!("diverged at {t:.3} s"),
        None => s.status.to_string(),
    };
    // First contact to the first tick that slowed the motion.
    let delay = |s: &Summary| match (s.first_contact_time, s.first_reaction_time) {
        (Some(c), Some(r)) => format!("{:.0}", (r - c) * 1e3),
        (Some(_), None) => "no reaction".into(),
        (None, _) => "no contact".into(),
    };
    type Cell = fn(&Summary) -> String;
    type Row = (String, Box<dyn Fn(&Summary) -> String>);
    let mut rows: Vec<Row> = Vec::new();
    if runs.iter().any(|(_, s)| s.diverged_at.is_some()) {
        rows.push(("status".into(), Box::new(status)));
    }
    let cells: [(&str, Cell); 14] = [
        ("peak contact force (N)", |s| {
            format!("{:.1}", s.peak_contact_force)
        }),
        ("final contact force (N)", |s| {
            format!("{:.1}", s.final_contact_force)
        }),
        // The final force is one sample of a signal that may oscillate in contact.
        ("mean contact force, last 0.5 s (N)", |s| {
            format!("{:.1}", s.mean_contact_force_last_0_5s)
        }),
        ("contact onsets", |s| s.contact_onsets.to_string()),
        ("max tick torque jump (N·m)", |s| {
            format!("{:.2}", s.max_tick_torque_jump)
        }),
        ("first contact time (s)", |s| {
            s.first_contact_time
                .map_or("none".into(), |t| format!("{t:.3}"))
        }),
        ("path end time (s)", |s| {
            s.path_end_time
                .map_or("not reached".into(), |t| format!("{t:.3}"))
        }),
        ("final time stamp (s)", |s| {
            format!("{:.3}", s.final_time_stamp)
        }),
        ("final fs", |s| format!("{:.3}", s.final_fs)),
        ("largest peak abs torque (N·m)", |s| {
            format!(
                "{:.2}",
                s.peak_abs_torque.iter().cloned().fold(0.0, f64::max)
            )
        }),
        ("final joint error ‖q − q1‖ (rad)", |s| {
            format!("{:.4}", s.final_joint_error)
        }),
        ("task completed", |s| {
            if s.final_joint_error < TASK_DONE_RAD {
                "yes"
            } else {
                "no"
            }
            .into()
        }),
        ("simulated time (s)", |s| format!("{:.3}", s.sim_duration)),
        ("wall time of the loop (s)", |s| {
            format!("{:.3}", s.wall_time_s)
        }),
    ];
    for (name, cell) in cells {
        rows.push((name.into(), Box::new(cell)));
        if name == "max tick torque jump (N·m)" {
            rows.push(("detection delay (ms)".into(), Box::new(delay)));
            rows.push((
                "still from (s)".into(),
                Box::new(move |s: &Summary| opt(s.still_from, 1.0, 3)),
            ));
        }
    }
    // The ISO/TS 15066 verdict, a pair of rows per obstacle (matched by name across runs).
    let names: Vec<String> = runs
        .first()
        .map(|(_, s)| s.obstacles.iter().map(|o| o.name.clone()).collect())
        .unwrap_or_default();
    for name in names {
        let find = move |s: &Summary| s.obstacles.iter().find(|o| o.name == name).cloned();
        let f2 = find.clone();
        let f3 = find.clone();
        let label = |v: &sim::iso::Verdict| format!("{} ({})", v.name, v.region);
        let first = runs
            .first()
            .and_then(|(_, s)| find(s))
            .expect("named from the first run");
        rows.push((
            format!("{}: peak / max 0.5 s mean contact force (N)", label(&first)),
            Box::new(move |s: &Summary| {
                find(s).map_or("-".into(), |v| {
                    let link = v
                        .link
                        .as_deref()
                        .map_or(String::new(), |l| format!(" ({l})"));
                    format!(
                        "{:.1} / {:.1}{link}",
                        v.peak_contact_force, v.max_mean_contact_force_0_5s
                    )
                })
            }),
        ));
        rows.push((
            format!("{}: ISO/TS 15066", label(&first)),
            Box::new(move |s: &Summary| {
                f2(s).map_or("-".into(), |v| match (v.verdict, v.quasi_static_margin) {
                    ("no_limit", _) => "no limit (object)".into(),
                    ("invalid", _) => "invalid (the run diverged)".into(),
                    (verdict, Some(q)) => format!(
                        "{verdict} (margins {:.0} / {:.0} N)",
                        v.transient_margin.unwrap_or(0.0),
                        q
                    ),
                    (verdict, None) => verdict.into(),
                })
            }),
        ));
        // Power and force limiting: the speed at the touch against the permissible one.
        if first.region != "object" {
            rows.push((
                format!("{}: impact / permissible speed (m/s)", label(&first)),
                Box::new(move |s: &Summary| {
                    f3(s).map_or("-".into(), |v| {
                        match (v.first_contact_speed, v.permissible_speed) {
                            (Some(a), Some(p)) => format!("{a:.3} / {p:.3}"),
                            (Some(a), None) => format!("{a:.3} / -"),
                            _ => "not touched".into(),
                        }
                    })
                }),
            ));
        }
    }
    if runs.iter().any(|(_, s)| s.isolation_agreement.is_some()) {
        rows.push((
            "contact link isolated right (share of contact ticks)".into(),
            Box::new(move |s: &Summary| opt(s.isolation_agreement, 100.0, 1) + " %"),
        ));
    }
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|(name, cell)| {
            std::iter::once(name.to_string())
                .chain(runs.iter().map(|(_, s)| cell(s)))
                .collect()
        })
        .collect();
    let header: Vec<String> = std::iter::once(String::new())
        .chain(runs.iter().map(|(label, _)| label.to_string()))
        .collect();
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            table
                .iter()
                .chain(std::iter::once(&header))
                .map(|r| r[c].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let pad = |s: &str, w: usize| format!("{s}{}", " ".repeat(w.saturating_sub(s.chars().count())));
    let line = |cells: &[String]| {
        let inner: Vec<String> = cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!(" {} ", pad(c, *w)))
            .collect();
        format!("|{}|\n", inner.join("|"))
    };
    let mut t = line(&header);
    let rule: Vec<String> = widths.iter().map(|w| "-".repeat(w + 2)).collect();
    t.push_str(&format!("|{}|\n", rule.join("|")));
    for r in &table {
        t.push_str(&line(r));
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A summary of a run not started, with the fields the table shows set; built from
    /// a simulation so it follows the fields `Summary` gains.
    fn summary() -> Summary {
        let sim = sim::Simulation::new(&sim::Scenario::seed()).unwrap();
        Summary {
            peak_contact_force: 216.04,
            final_contact_force: 90.0,
            mean_contact_force_last_0_5s: 88.84,
            contact_onsets: 3,
            max_tick_torque_jump: 12.345,
            first_contact_time: Some(1.45),
            ..sim.summary()
        }
    }

    fn row<'a>(table: &'a str, name: &str) -> Vec<&'a str> {
        let line = table
            .lines()
            .find(|l| l.starts_with(&format!("| {name} ")))
            .unwrap_or_else(|| panic!("no row {name:?} in\n{table}"));
        line.split('|')
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .collect()
    }

    #[test]
    fn the_table_shows_the_closing_window_onsets_and_torque_jumps() {
        let (off, mut on) = (summary(), summary());
        on.mean_contact_force_last_0_5s = 17.96;
        on.contact_onsets = 1;
        on.max_tick_torque_jump = 0.5;
        let t = comparison_table(&[("scaling off", &off), ("scaling on", &on)]);
        assert_eq!(
            row(&t, "mean contact force, last 0.5 s (N)")[1..],
            ["88.8", "18.0"]
        );
        assert_eq!(row(&t, "contact onsets")[1..], ["3", "1"]);
        assert_eq!(
            row(&t, "max tick torque jump (N·m)")[1..],
            ["12.35", "0.50"]
        );
        // Right after the final force, which it qualifies.
        let order: Vec<usize> = ["final contact force", "mean contact force, last 0.5 s"]
            .iter()
            .map(|n| t.find(n).unwrap())
            .collect();
        assert!(order[0] < order[1]);
        assert!(!t.contains("status"));
        // Every line has the same width: the columns line up.
        let widths: Vec<usize> = t.lines().map(|l| l.chars().count()).collect();
        assert!(widths.iter().all(|&w| w == widths[0]), "{t}");
    }

    #[test]
    fn many_runs_get_a_column_each_with_delay_stillness_and_completion() {
        let mut fast = summary();
        fast.first_reaction_time = Some(1.455);
        fast.still_from = Some(2.4);
        fast.final_joint_error = 1e-4;
        let idle = Summary {
            first_contact_time: None,
            ..summary()
        };
        let t = comparison_table(&[("a", &summary()), ("b", &fast), ("c", &idle)]);
        assert_eq!(
            row(&t, "detection delay (ms)")[1..],
            ["no reaction", "5", "no contact"]
        );
        assert_eq!(row(&t, "still from (s)")[1..], ["none", "2.400", "none"]);
        assert_eq!(row(&t, "task completed")[1..], ["no", "yes", "no"]);
        let widths: Vec<usize> = t.lines().map(|l| l.chars().count()).collect();
        assert!(widths.iter().all(|&w| w == widths[0]), "{t}");
    }

    #[test]
    fn a_diverged_run_is_named_in_a_status_row() {
        let mut on = summary();
        on.status = "diverged";
        on.diverged_at = Some(0.012);
        let t = comparison_table(&[("scaling off", &summary()), ("scaling on", &on)]);
        assert_eq!(row(&t, "status")[1..], ["ok", "diverged at 0.012 s"]);
    }
}
