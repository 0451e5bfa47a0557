//! The comparison table of two runs (Markdown, also printed on the terminal).

use sim::Summary;

/// Markdown table comparing two summaries (scaling off vs on).
pub fn comparison_table(off: &Summary, on: &Summary) -> String {
    let opt = |v: Option<f64>| v.map_or("none".to_string(), |t| format!("{t:.3}"));
    let peak = |s: &Summary| s.peak_abs_torque.iter().cloned().fold(0.0, f64::max);
    let rows: Vec<(&str, String, String)> = vec![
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
    ];
    let w0 = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let w1 = rows
        .iter()
        .map(|r| r.1.len())
        .max()
        .unwrap_or(0)
        .max("scaling off".len());
    let w2 = rows
        .iter()
        .map(|r| r.2.len())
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
