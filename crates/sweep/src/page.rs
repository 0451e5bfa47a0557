//! `DIR/sweep.md`: counts, the best cases by a metric, line plots (one axis) or heatmaps
//! (two axes or more: the first two, averaged over the rest), and the trade-off a user
//! tunes thresholds with: sustained contact force against false slowdowns.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::plots::{heatmap, line_plot, scatter, Heat, Line, Point};
use crate::table::{Cell, Row};
use crate::SweepError;

/// The default ranking: the sustained contact force, lowest first.
pub const DEFAULT_METRIC: &str = "mean_contact_force_last_0_5s";

/// The metrics plotted against the axes, when they are columns: sustained force, peak
/// force, the time stamp reached (the motion completes at t_start + duration).
const PLOTTED: [(&str, &str); 3] = [
    (
        "mean_contact_force_last_0_5s",
        "sustained force (N, mean of the last 0.5 s)",
    ),
    ("peak_contact_force", "peak contact force (N)"),
    ("final_time_stamp", "time stamp reached (s)"),
];

/// What the page needs from the sweep file; kept in the table's metadata so that the
/// merge of a cluster's shards writes the same page.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PageSpec {
    pub file: String,
    /// Grid axes, in file order.
    pub axes: Vec<String>,
    /// `[random]` fields.
    pub random: Vec<String>,
    pub metric: String,
    /// The fields whose settings are the points of the trade-off plot.
    pub tune: Vec<String>,
}

impl PageSpec {
    pub fn of(spec: &crate::Spec) -> PageSpec {
        PageSpec {
            file: spec.file(),
            axes: spec.axes.iter().map(|a| a.field.clone()).collect(),
            random: spec
                .random
                .iter()
                .flat_map(|r| r.fields.iter().map(|f| f.field.clone()))
                .collect(),
            metric: spec
                .report
                .metric
                .clone()
                .unwrap_or_else(|| DEFAULT_METRIC.to_string()),
            tune: if spec.report.tune.is_empty() {
                spec.axes
                    .first()
                    .map(|a| vec![a.field.clone()])
                    .unwrap_or_default()
            } else {
                spec.report.tune.clone()
            },
        }
    }
}

/// The value of swept `field` in `row` as a label: a scalar as is, a vector `[a, b, c]`.
pub fn label(row: &Row, field: &str) -> String {
    if let Some(c) = row.get(field) {
        return c.text();
    }
    let parts: Vec<String> = (0..)
        .map_while(|i| row.get(&format!("{field}[{i}]")).map(Cell::text))
        .collect();
    format!("[{}]", parts.join(", "))
}

fn num(row: &Row, col: &str) -> Option<f64> {
    row.get(col)
        .and_then(Cell::as_f64)
        .filter(|x| x.is_finite())
}

fn ok(row: &Row) -> bool {
    row.get("status") == Some(&Cell::Str("ok".into()))
}

/// Distinct labels of `field` in case order (the sweep file's order of the values).
fn levels(rows: &[Row], field: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        let l = label(r, field);
        if !out.contains(&l) {
            out.push(l);
        }
    }
    out
}

/// Writes `sweep.md` and its plots (`plots/*.svg`) into `out`. `rows` in case order.
pub fn write_page(out: &Path, rows: &[Row], spec: &PageSpec) -> Result<(), SweepError> {
    let plots = out.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| {
        SweepError::Other(format!(
            "{}: cannot create the folder: {e}",
            plots.display()
        ))
    })?;
    let mut md = String::new();
    let count = |s: &str| {
        rows.iter()
            .filter(|r| r.get("status") == Some(&Cell::Str(s.into())))
            .count()
    };
    let loop_s: f64 = rows.iter().filter_map(|r| num(r, "wall_time_s")).sum();
    let _ = writeln!(md, "# Sweep `{}`\n", spec.file);
    let _ = writeln!(
        md,
        "{} cases: {} ok, {} diverged, {} invalid; {:.1} s of simulation loops in all. \
         Every row is in `results.parquet` and `results.csv`.\n",
        rows.len(),
        count("ok"),
        count("diverged"),
        count("invalid"),
        loop_s
    );
    for r in rows.iter().filter(|r| !ok(r)).take(5) {
        let _ = writeln!(
            md,
            "- case {}: {}: {}",
            label(r, "case_id"),
            label(r, "status"),
            label(r, "message")
        );
    }
    if rows.iter().any(|r| !ok(r)) {
        md.push('\n');
    }

    // Best cases.
    let metric = &spec.metric;
    if !rows.iter().any(|r| num(r, metric).is_some()) {
        let numeric: Vec<&String> = rows
            .first()
            .map(|r| {
                r.iter()
                    .filter(|(_, c)| c.as_f64().is_some())
                    .map(|(k, _)| k)
                    .collect()
            })
            .unwrap_or_default();
        let names: Vec<&str> = numeric.iter().map(|s| s.as_str()).take(40).collect();
        return Err(SweepError::Other(format!(
            "--metric {metric}: not a numeric column of the results (the results are written; \
             run again with another --metric to redo the page); numeric columns: {}",
            names.join(", ")
        )));
    }
    let mut best: Vec<&Row> = rows
        .iter()
        .filter(|r| ok(r) && num(r, metric).is_some())
        .collect();
    best.sort_by(|a, b| num(a, metric).partial_cmp(&num(b, metric)).expect("finite"));
    let _ = writeln!(md, "## Best cases by `{metric}` (lowest first)\n");
    let mut head = vec!["case".to_string()];
    let fields: Vec<String> = spec.axes.iter().chain(&spec.random).cloned().collect();
    head.extend(fields.iter().map(|f| format!("`{f}`")));
    let shown = [
        metric.as_str(),
        "peak_contact_force",
        "final_time_stamp",
        "min_fs",
    ];
    let mut cols: Vec<&str> = Vec::new();
    for c in shown {
        if !cols.contains(&c) && rows.iter().any(|r| r.contains_key(c)) {
            cols.push(c);
        }
    }
    head.extend(cols.iter().map(|c| format!("`{c}`")));
    let _ = writeln!(md, "| {} |", head.join(" | "));
    let _ = writeln!(md, "|{}", " --- |".repeat(head.len()));
    for r in best.iter().take(10) {
        let mut cells = vec![label(r, "case_id")];
        cells.extend(fields.iter().map(|f| label(r, f)));
        cells.extend(
            cols.iter()
                .map(|c| num(r, c).map_or(label(r, c), |x| format!("{x:.4}"))),
        );
        let _ = writeln!(md, "| {} |", cells.join(" | "));
    }
    md.push('\n');

    // The metrics against the axes that vary.
    let varying: Vec<&String> = spec
        .axes
        .iter()
        .filter(|a| levels(rows, a).len() > 1)
        .collect();
    let mut metrics: Vec<(String, String)> = PLOTTED
        .iter()
        .filter(|(c, _)| rows.iter().any(|r| num(r, c).is_some()))
        .map(|(c, t)| (c.to_string(), t.to_string()))
        .collect();
    // Verdict columns (per-obstacle ISO verdicts and the like, as they are added to the
    // summary): plotted as the share of cases where they hold.
    if let Some(first) = rows.iter().find(|r| ok(r)) {
        for (k, c) in first {
            if k.contains("verdict") && matches!(c, Cell::Bool(_) | Cell::Int(_) | Cell::Float(_)) {
                metrics.push((k.clone(), format!("{k} (share of cases)")));
            }
        }
    }
    if !metrics.iter().any(|(c, _)| c == metric) {
        metrics.push((metric.clone(), metric.clone()));
    }
    let okrows: Vec<&Row> = rows.iter().filter(|r| ok(r)).collect();
    match varying.as_slice() {
        [] => {}
        [axis] => {
            let xs = levels(rows, axis);
            let _ = writeln!(md, "## Against `{axis}`\n\nMean over the cases at each value (the points: every case).\n");
            for (col, title) in &metrics {
                let mut lines = Line {
                    x_labels: xs.clone(),
                    mean: vec![None; xs.len()],
                    points: Vec::new(),
                };
                let mut acc = vec![(0.0, 0usize); xs.len()];
                for r in &okrows {
                    if let (Some(i), Some(y)) =
                        (xs.iter().position(|x| *x == label(r, axis)), num(r, col))
                    {
                        acc[i].0 += y;
                        acc[i].1 += 1;
                        lines.points.push((i, y));
                    }
                }
                lines.mean = acc
                    .iter()
                    .map(|(s, n)| (*n > 0).then(|| s / *n as f64))
                    .collect();
                let name = format!("{}_vs_{}.svg", file_part(col), file_part(axis));
                line_plot(&plots.join(&name), title, axis, &lines)?;
                let _ = writeln!(md, "![{title}](plots/{name})\n");
            }
        }
        [a, b, rest @ ..] => {
            let (xa, xb) = (levels(rows, a), levels(rows, b));
            let over = if rest.is_empty() {
                String::new()
            } else {
                format!(
                    ", averaged over {}",
                    rest.iter()
                        .map(|f| format!("`{f}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            let _ = writeln!(
                md,
                "## `{a}` × `{b}`\n\nMean over the cases of each cell{over}.\n"
            );
            for (col, title) in &metrics {
                let mut acc = vec![vec![(0.0, 0usize); xa.len()]; xb.len()];
                for r in &okrows {
                    let i = xa.iter().position(|x| *x == label(r, a));
                    let j = xb.iter().position(|x| *x == label(r, b));
                    if let (Some(i), Some(j), Some(y)) = (i, j, num(r, col)) {
                        acc[j][i].0 += y;
                        acc[j][i].1 += 1;
                    }
                }
                let heat = Heat {
                    x_labels: xa.clone(),
                    y_labels: xb.clone(),
                    values: acc
                        .iter()
                        .map(|row| {
                            row.iter()
                                .map(|(s, n)| (*n > 0).then(|| s / *n as f64))
                                .collect()
                        })
                        .collect(),
                };
                let name = format!("{}_{}_x_{}.svg", file_part(col), file_part(a), file_part(b));
                heatmap(&plots.join(&name), title, a, b, &heat)?;
                let _ = writeln!(md, "![{title}](plots/{name})\n");
            }
        }
    }
    trade_off(&mut md, &plots, rows, spec)?;
    crate::table::atomic_write(&out.join("sweep.md"), |f| {
        use std::io::Write as _;
        f.write_all(md.as_bytes()).map_err(|e| e.to_string())
    })
}

/// The trade-off: per setting of the tuned fields, the worst sustained force over the cases
/// that touched something, against the share of the cases that touched nothing in which
/// fs still fell below 0.95 (false slowdowns).
fn trade_off(
    md: &mut String,
    plots: &Path,
    rows: &[Row],
    spec: &PageSpec,
) -> Result<(), SweepError> {
    if spec.tune.is_empty() {
        return Ok(());
    }
    #[derive(Default)]
    struct Acc {
        worst_force: Option<f64>,
        untouched: usize,
        false_slowdowns: usize,
        cases: usize,
    }
    let mut groups: BTreeMap<usize, (String, Acc)> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    for r in rows.iter().filter(|r| ok(r)) {
        let key = spec
            .tune
            .iter()
            .map(|f| format!("{f}={}", label(r, f)))
            .collect::<Vec<_>>()
            .join(", ");
        let idx = match order.iter().position(|k| *k == key) {
            Some(i) => i,
            None => {
                order.push(key.clone());
                order.len() - 1
            }
        };
        let acc = &mut groups.entry(idx).or_insert_with(|| (key, Acc::default())).1;
        acc.cases += 1;
        let touched = num(r, "contact_onsets").is_some_and(|n| n > 0.0);
        if touched {
            if let Some(f) = num(r, "mean_contact_force_last_0_5s") {
                acc.worst_force = Some(acc.worst_force.map_or(f, |w: f64| w.max(f)));
            }
        } else {
            acc.untouched += 1;
            acc.false_slowdowns += usize::from(r.get("false_slowdown") == Some(&Cell::Bool(true)));
        }
    }
    let _ = writeln!(
        md,
        "## Trade-off: sustained force against false slowdowns\n\n\
         One point per setting of {}: the largest sustained force (mean of the last 0.5 s) \
         over its cases that touched the obstacle, against the share of its cases that \
         touched nothing in which fs still fell below 0.95 (a false slowdown: the arm slowed \
         for noise or model error).\n",
        spec.tune
            .iter()
            .map(|f| format!("`{f}`"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(md, "| # | setting | cases | worst sustained force (N) | false slowdowns |\n| --- | --- | --- | --- | --- |");
    let mut points = Vec::new();
    for (i, (key, a)) in &groups {
        let share = (a.untouched > 0).then(|| a.false_slowdowns as f64 / a.untouched as f64);
        let _ = writeln!(
            md,
            "| {} | {key} | {} | {} | {} |",
            i + 1,
            a.cases,
            a.worst_force
                .map_or("no contact".into(), |f| format!("{f:.2}")),
            share.map_or("no untouched case".into(), |s| format!(
                "{}/{} ({:.0} %)",
                a.false_slowdowns,
                a.untouched,
                100.0 * s
            )),
        );
        if let (Some(f), Some(s)) = (a.worst_force, share) {
            points.push(Point {
                label: format!("{}", i + 1),
                x: 100.0 * s,
                y: f,
            });
        }
    }
    md.push('\n');
    if points.is_empty() {
        let _ = writeln!(
            md,
            "No setting has both cases that touched the obstacle and cases that did not: \
             sweep the wall position out of reach too to see the trade-off.\n"
        );
        return Ok(());
    }
    let name = "trade_off.svg";
    scatter(
        &plots.join(name),
        "sustained force vs false slowdowns (labels: # of the table)",
        "false slowdowns (% of the cases that touched nothing)",
        "worst sustained force (N)",
        &points,
    )?;
    let _ = writeln!(md, "![trade-off](plots/{name})\n");
    Ok(())
}

/// A column or field name as a file name part.
fn file_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
