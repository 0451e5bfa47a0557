//! The signals a scope slot can show, and the series each one draws.

use eframe::egui::Color32;

use super::ScopeData;

/// What a scope slot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScopeKind {
    /// Commanded joint torques u (N·m).
    Torques,
    /// Estimated external joint torques τ̂ext (N·m), the ones the scaling used.
    TauExt,
    /// |τ̂ext| (Euclidean norm over the joints, N·m) with the scaling's thresholds.
    TauExtNorm,
    /// Joint positions q (solid) and desired qd (dashed), rad.
    Positions,
    /// Tracking error qd − q (rad).
    TrackingError,
    /// Joint velocities q̇ (rad/s).
    Velocities,
    /// Time stamp s (s) and its rate fs.
    TimeStamp,
    /// Normal contact force fn and its estimate n·F̂ from τ̂ext (N).
    NormalForce,
    /// `[pfl]`: each body region's approach speed against its permissible speed (m/s).
    Approach,
}

impl ScopeKind {
    pub const ALL: [ScopeKind; 9] = [
        ScopeKind::Torques,
        ScopeKind::NormalForce,
        ScopeKind::TimeStamp,
        ScopeKind::TauExt,
        ScopeKind::TauExtNorm,
        ScopeKind::Positions,
        ScopeKind::TrackingError,
        ScopeKind::Velocities,
        ScopeKind::Approach,
    ];

    /// The kinds a run can show: the approach scope only when the scenario follows body
    /// regions (`[pfl]` with a body-region obstacle, `regions` not empty).
    pub fn offered(regions: usize) -> impl Iterator<Item = ScopeKind> {
        Self::ALL
            .into_iter()
            .filter(move |k| *k != ScopeKind::Approach || regions > 0)
    }

    /// The slot's title: what and in which unit.
    pub fn title(self) -> &'static str {
        match self {
            ScopeKind::Torques => "torques u (N·m)",
            ScopeKind::TauExt => "τext estimate (N·m)",
            ScopeKind::TauExtNorm => "|τext| vs thresholds (N·m)",
            ScopeKind::Positions => "q, qd dashed (rad)",
            ScopeKind::TrackingError => "error qd − q (rad)",
            ScopeKind::Velocities => "velocities (rad/s)",
            ScopeKind::TimeStamp => "s (s), fs at right",
            ScopeKind::NormalForce => "normal force (N)",
            ScopeKind::Approach => "approach vs permissible (m/s)",
        }
    }

    /// Short name in the hover readout.
    pub fn short(self) -> &'static str {
        match self {
            ScopeKind::Torques => "u",
            ScopeKind::TauExt => "τext",
            ScopeKind::TauExtNorm => "|τext|",
            ScopeKind::Positions => "q",
            ScopeKind::TrackingError => "qd−q",
            ScopeKind::Velocities => "qdot",
            ScopeKind::TimeStamp => "s, fs",
            ScopeKind::NormalForce => "fn, est.",
            ScopeKind::Approach => "approach",
        }
    }
}

/// Where a series' value at tick i comes from.
#[derive(Clone, Copy)]
pub enum Source<'a> {
    Scalar(&'a [f64]),
    Joint(&'a [f32]),
    /// `a[i] − b[i]`.
    Difference(&'a [f32], &'a [f32]),
    /// Euclidean norm over the joints at tick i.
    Norm(&'a [Vec<f32>]),
    /// `a[i] − b[i]` of two `f64` columns (an overlaid log's).
    Differences(&'a [f64], &'a [f64]),
}

impl Source<'_> {
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Source::Scalar(v) => v[i],
            Source::Joint(v) => v[i] as f64,
            Source::Difference(a, b) => a[i] as f64 - b[i] as f64,
            Source::Differences(a, b) => a[i] - b[i],
            Source::Norm(columns) => columns
                .iter()
                .map(|c| (c[i] as f64).powi(2))
                .sum::<f64>()
                .sqrt(),
        }
    }
}

/// Where a series is in a `log.csv` (the overlaid run's): one column, or the difference
/// of two (`a − b`).
#[derive(Clone, Debug, PartialEq)]
pub enum LogColumn {
    Name(String),
    Difference(String, String),
}

/// One line of a scope.
pub struct Series<'a> {
    pub name: String,
    pub color: Color32,
    /// A reference (desired) line: dashed, and not tested for the two-tick cycle.
    pub reference: bool,
    pub source: Source<'a>,
    /// Its column in the log, for the overlaid run (`None`: the log does not have it,
    /// as the measured velocities).
    pub column: Option<LogColumn>,
}

/// A series of one `f64` column, in the log as `column`.
fn scalar<'a>(
    name: &str,
    color: Color32,
    reference: bool,
    source: &'a [f64],
    column: &str,
) -> Series<'a> {
    Series {
        name: name.into(),
        color,
        reference,
        source: Source::Scalar(source),
        column: Some(LogColumn::Name(column.into())),
    }
}

/// Colour of series `k` in the palette the exported plots use.
pub fn palette(k: usize) -> Color32 {
    let [r, g, b] = report::palette::series_rgb(k);
    Color32::from_rgb(r, g, b)
}

/// The colour of the contact force fn: that of a single run in the exported
/// `contact_force.png` (palette 0, red), and not the orange of j1 and the 3D view's contact
/// sphere and collision shapes.
pub fn normal_force_color() -> Color32 {
    palette(0)
}

/// The legend name of each joint: the model's joint names without the prefix they all
/// share up to an underscore ("right_j0".."right_j6" → "j0".."j6"), so seven entries fit
/// a scope's width; the prefix is returned separately for the header.
pub fn short_names(names: &[String]) -> (String, Vec<String>) {
    let Some(first) = names.first() else {
        return (String::new(), Vec::new());
    };
    let mut common = first.len();
    for n in &names[1..] {
        common = common.min(
            first
                .bytes()
                .zip(n.bytes())
                .take_while(|(a, b)| a == b)
                .count(),
        );
    }
    let cut = first[..common].rfind('_').map_or(0, |p| p + 1);
    if names.len() < 2 || cut == 0 {
        return (String::new(), names.to_vec());
    }
    (
        first[..cut].to_owned(),
        names.iter().map(|n| n[cut..].to_owned()).collect(),
    )
}

/// The series slot `kind` draws from `data`, with joints named `names` and the body
/// regions `[pfl]` follows named `regions` (the log's column names end in them).
pub fn series<'a>(
    kind: ScopeKind,
    data: &'a ScopeData,
    names: &[String],
    regions: &[String],
) -> Vec<Series<'a>> {
    let joint = |j: usize| {
        names
            .get(j)
            .cloned()
            .unwrap_or_else(|| format!("joint {j}"))
    };
    let column = |group: &str, j: usize| {
        names
            .get(j)
            .map(|n| LogColumn::Name(format!("{group}_{n}")))
    };
    let per_joint = |columns: &'a [Vec<f32>], group: Option<&str>| -> Vec<Series<'a>> {
        columns
            .iter()
            .enumerate()
            .map(|(j, c)| Series {
                name: joint(j),
                color: palette(j),
                reference: false,
                source: Source::Joint(c),
                column: group.and_then(|g| column(g, j)),
            })
            .collect()
    };
    match kind {
        ScopeKind::Torques => per_joint(&data.u, Some("u")),
        ScopeKind::TauExt => per_joint(&data.tau_ext, Some("tau_ext")),
        // The log has the desired velocities only, not the measured ones.
        ScopeKind::Velocities => per_joint(&data.qdot, None),
        ScopeKind::TauExtNorm => vec![Series {
            name: "|τext|".into(),
            color: palette(3),
            reference: false,
            source: Source::Norm(&data.tau_ext),
            column: Some(LogColumn::Name("tau_ext_norm".into())),
        }],
        ScopeKind::Positions => {
            let mut out = per_joint(&data.q, Some("q"));
            out.extend(data.qd.iter().enumerate().map(|(j, c)| Series {
                name: format!("{} desired", joint(j)),
                color: palette(j),
                reference: true,
                source: Source::Joint(c),
                column: column("q_des", j),
            }));
            out
        }
        ScopeKind::TrackingError => data
            .qd
            .iter()
            .zip(&data.q)
            .enumerate()
            .map(|(j, (qd, q))| Series {
                name: joint(j),
                color: palette(j),
                reference: false,
                source: Source::Difference(qd, q),
                column: names
                    .get(j)
                    .map(|n| LogColumn::Difference(format!("q_des_{n}"), format!("q_{n}"))),
            })
            .collect(),
        ScopeKind::TimeStamp => vec![
            scalar("s", palette(3), false, &data.s, "s"),
            scalar("fs", palette(2), false, &data.fs, "fs"),
        ],
        ScopeKind::NormalForce => vec![
            scalar(
                "fn",
                normal_force_color(),
                false,
                &data.normal_force,
                "normal_force",
            ),
            scalar(
                "fn estimate",
                palette(5),
                true,
                &data.normal_force_estimate,
                "normal_force_estimate",
            ),
        ],
        // Each region's approach speed solid, its permissible speed dashed in the same
        // colour: the approach should be under the dashed line when contact comes.
        ScopeKind::Approach => (data.pfl_speed.iter().zip(&data.pfl_permissible))
            .enumerate()
            .flat_map(|(k, (speed, permissible))| {
                let region = regions
                    .get(k)
                    .cloned()
                    .unwrap_or_else(|| format!("region {k}"));
                let color = palette(k);
                [
                    scalar(
                        &format!("{region} approach"),
                        color,
                        false,
                        speed,
                        &format!("pfl_speed_{region}"),
                    ),
                    scalar(
                        &format!("{region} permissible"),
                        color,
                        true,
                        permissible,
                        &format!("pfl_permissible_{region}"),
                    ),
                ]
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_names_lose_only_their_shared_prefix() {
        let names: Vec<String> = (0..7).map(|j| format!("right_j{j}")).collect();
        let (prefix, short) = short_names(&names);
        assert_eq!(prefix, "right_");
        assert_eq!(short[3], "j3");
        let odd = vec!["shoulder".to_owned(), "elbow".to_owned()];
        assert_eq!(short_names(&odd), (String::new(), odd.clone()));
        let one = vec!["right_j0".to_owned()];
        assert_eq!(short_names(&one).1, one);
    }

    #[test]
    fn sources_compute_difference_and_norm() {
        let a = [3.0f32, 1.0];
        let b = [1.0f32, 1.0];
        assert_eq!(Source::Difference(&a, &b).at(0), 2.0);
        let cols = vec![vec![3.0f32], vec![4.0f32]];
        assert_eq!(Source::Norm(&cols).at(0), 5.0);
        // The GUI's joint colours are the exported plots'.
        let [r, g, b] = report::palette::SERIES_RGB[3];
        assert_eq!(palette(3), Color32::from_rgb(r, g, b));
    }
}
