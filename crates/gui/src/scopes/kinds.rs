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
}

impl ScopeKind {
    pub const ALL: [ScopeKind; 8] = [
        ScopeKind::Torques,
        ScopeKind::NormalForce,
        ScopeKind::TimeStamp,
        ScopeKind::TauExt,
        ScopeKind::TauExtNorm,
        ScopeKind::Positions,
        ScopeKind::TrackingError,
        ScopeKind::Velocities,
    ];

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
}

impl Source<'_> {
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Source::Scalar(v) => v[i],
            Source::Joint(v) => v[i] as f64,
            Source::Difference(a, b) => a[i] as f64 - b[i] as f64,
            Source::Norm(columns) => columns
                .iter()
                .map(|c| (c[i] as f64).powi(2))
                .sum::<f64>()
                .sqrt(),
        }
    }
}

/// One line of a scope.
pub struct Series<'a> {
    pub name: String,
    pub color: Color32,
    /// A reference (desired) line: dashed, and not tested for the two-tick cycle.
    pub reference: bool,
    pub source: Source<'a>,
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

/// The series slot `kind` draws from `data`, with joints named `names`.
pub fn series<'a>(kind: ScopeKind, data: &'a ScopeData, names: &[String]) -> Vec<Series<'a>> {
    let joint = |j: usize| {
        names
            .get(j)
            .cloned()
            .unwrap_or_else(|| format!("joint {j}"))
    };
    let per_joint = |columns: &'a [Vec<f32>]| -> Vec<Series<'a>> {
        columns
            .iter()
            .enumerate()
            .map(|(j, c)| Series {
                name: joint(j),
                color: palette(j),
                reference: false,
                source: Source::Joint(c),
            })
            .collect()
    };
    match kind {
        ScopeKind::Torques => per_joint(&data.u),
        ScopeKind::TauExt => per_joint(&data.tau_ext),
        ScopeKind::Velocities => per_joint(&data.qdot),
        ScopeKind::TauExtNorm => vec![Series {
            name: "|τext|".into(),
            color: palette(3),
            reference: false,
            source: Source::Norm(&data.tau_ext),
        }],
        ScopeKind::Positions => {
            let mut out = per_joint(&data.q);
            out.extend(data.qd.iter().enumerate().map(|(j, c)| Series {
                name: format!("{} desired", joint(j)),
                color: palette(j),
                reference: true,
                source: Source::Joint(c),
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
            })
            .collect(),
        ScopeKind::TimeStamp => vec![
            Series {
                name: "s".into(),
                color: palette(3),
                reference: false,
                source: Source::Scalar(&data.s),
            },
            Series {
                name: "fs".into(),
                color: palette(2),
                reference: false,
                source: Source::Scalar(&data.fs),
            },
        ],
        ScopeKind::NormalForce => vec![
            Series {
                name: "fn".into(),
                color: normal_force_color(),
                reference: false,
                source: Source::Scalar(&data.normal_force),
            },
            Series {
                name: "fn estimate".into(),
                color: palette(5),
                reference: true,
                source: Source::Scalar(&data.normal_force_estimate),
            },
        ],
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
