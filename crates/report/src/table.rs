//! The comparison table of two runs (Markdown, also printed on the terminal).

use sim::Summary;

/// Markdown table comparing two summaries (scaling off vs on).
pub fn comparison_table(off: &Summary, on: &Summary) -> String {
    let opt = |v: Option<f64>| v.map_or("none".to_string(), |t| format!("{t:.3}"));
    let peak = |s: &Summary| s.peak_abs_torque.iter().cloned().fold(0.0, f64::max);
    let status = |s: &Summary| match s.diverged_at {
        Some(t) => format!("diverged at {t:.3} s"),
        None => s.status.to_string(),
    };
    let diverged = off.diverged_at.is_some() || on.diverged_at.is_some();
    let mut rows: Vec<(&str, String, String)> = Vec::new();
    if diverged {
        rows.push(("status", status(off), status(on)));
    }
    rows.extend([
        (
            "peak contact force (N)",
            format!("{:.1}", off.peak_contact_force),
            format!("{:.1}", on.peak_contact_force),
        ),
        (
            "final contact force (N)",
            format!("{:.1}", off.final_contact_force),
            format!("{:.1}", on.final_contact_force),
        ),
        // The final force is one sample of a signal that may oscillate in contact.
        (
            "mean contact force, last 0.5 s (N)",
            format!("{:.1}", off.mean_contact_force_last_0_5s),
            format!("{:.1}", on.mean_contact_force_last_0_5s),
        ),
        (
            "contact onsets",
            off.contact_onsets.to_string(),
            on.contact_onsets.to_string(),
        ),
        (
            "max tick torque jump (N·m)",
            format!("{:.2}", off.max_tick_torque_jump),
            format!("{:.2}", on.max_tick_torque_jump),
        ),
        (
            "first contact time (s)",
            opt(off.first_contact_time),
            opt(on.first_contact_time),
        ),
        (
            "final time stamp (s)",
            format!("{:.3}", off.final_time_stamp),
            format!("{:.3}", on.final_time_stamp),
        ),
        (
            "final fs",
            format!("{:.3}", off.final_fs),
            format!("{:.3}", on.final_fs),
        ),
        (
            "largest peak abs torque (N·m)",
            format!("{:.2}", peak(off)),
            format!("{:.2}", peak(on)),
        ),
        (
            "final joint error ‖q − q1‖ (rad)",
            format!("{:.4}", off.final_joint_error),
            format!("{:.4}", on.final_joint_error),
        ),
        (
            "simulated time (s)",
            format!("{:.3}", off.sim_duration),
            format!("{:.3}", on.sim_duration),
        ),
        (
            "wall time of the loop (s)",
            format!("{:.3}", off.wall_time_s),
            format!("{:.3}", on.wall_time_s),
        ),
    ]);
    let w0 = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let w1 = rows
        .iter()
        .map(|r| r.1.chars().count())
        .max()
        .unwrap_or(0)
        .max("scaling off".len());
    let w2 = rows
        .iter()
        .map(|r| r.2.chars().count())
        .max()
        .unwrap_or(0)
        .max("scaling on".len());
    let pad = |s: &str, w: usize| format!("{s}{}", " ".repeat(w.saturating_sub(s.chars().count())));
    let mut t = format!(
        "| {} | {} | {} |\n|{}|{}|{}|\n",
        pad("", w0),
        pad("scaling off", w1),
        pad("scaling on", w2),
        "-".repeat(w0 + 2),
        "-".repeat(w1 + 2),
        "-".repeat(w2 + 2)
    );
    for (name, a, b) in rows {
        t.push_str(&format!(
            "| {} | {} | {} |\n",
            pad(name, w0),
            pad(&a, w1),
            pad(&b, w2)
        ));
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
        let t = comparison_table(&off, &on);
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
    fn a_diverged_run_is_named_in_a_status_row() {
        let mut on = summary();
        on.status = "diverged";
        on.diverged_at = Some(0.012);
        let t = comparison_table(&summary(), &on);
        assert_eq!(row(&t, "status")[1..], ["ok", "diverged at 0.012 s"]);
    }
}
