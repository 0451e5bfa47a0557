//! `[[disturbances]]`: external forces on the robot's links, as a person pushing the arm
//! on purpose (how false stops are tested): a link, a point on it in the link's frame (m),
//! and the force there in the world frame (N) as keyframes over time. The plant adds
//! `J(p)ᵀ F` to its joint torques; the controller and the estimators only see its effect.

use serde::{Deserialize, Serialize};

use super::{Scenario, ScenarioError};

/// One pushed point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// The link (URDF link or frame name) the force acts on.
    pub link: String,
    /// The point of application in the link's frame (m).
    #[serde(default)]
    pub point: [f64; 3],
    /// The force over time, in time order: `[{ t = 0.5, force = [0.0, 0.0, -20.0] }, ...]`,
    /// linear between keyframes, none before the first or after the last, held over each
    /// control period from the tick's time on (as u is).
    pub keyframes: Vec<ForceKeyframe>,
}

/// The force (N, world frame) at time `t` (s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceKeyframe {
    /// Time of the keyframe (s).
    pub t: f64,
    /// The force there `[fx, fy, fz]` (N, world frame).
    pub force: [f64; 3],
}

impl DisturbanceSpec {
    /// The force at `t` (N, world): linear between the keyframes around `t`, exactly a
    /// keyframe's value at its time, none before the first or after the last. The plant
    /// holds it over each control period from the tick's time on, as it holds u.
    pub fn force_at(&self, t: f64) -> [f64; 3] {
        let k = &self.keyframes;
        let (Some(first), Some(last)) = (k.first(), k.last()) else {
            return [0.0; 3];
        };
        if t < first.t || t > last.t {
            return [0.0; 3];
        }
        let i = k.partition_point(|f| f.t <= t).max(1);
        let a = &k[i - 1];
        if a.t == t || i >= k.len() {
            return a.force;
        }
        let b = &k[i];
        let w = (t - a.t) / (b.t - a.t);
        [0, 1, 2].map(|j| a.force[j] + w * (b.force[j] - a.force[j]))
    }
}

impl Scenario {
    /// The keyframes: finite, in strictly increasing time, at least one per entry.
    pub(crate) fn validate_disturbances(&self) -> Result<(), ScenarioError> {
        for (i, d) in self.disturbances.iter().enumerate() {
            let at = |f: &str| format!("disturbances[{i}].{f}");
            if let Some(j) = d.point.iter().position(|x| !x.is_finite()) {
                return Err(self.error_at(
                    &at("point"),
                    format!("entry {j} is {}, must be finite (m)", d.point[j]),
                ));
            }
            if d.keyframes.is_empty() {
                return Err(self.error_at(
                    &at("keyframes"),
                    "is empty; give at least one { t = ..., force = [fx, fy, fz] }",
                ));
            }
            for (k, f) in d.keyframes.iter().enumerate() {
                let here = at(&format!("keyframes[{k}]"));
                if !f.t.is_finite() || f.t < 0.0 {
                    return Err(self.error_at(
                        &format!("{here}.t"),
                        format!("is {}, must be a finite time >= 0 (s)", f.t),
                    ));
                }
                if let Some(j) = f.force.iter().position(|x| !x.is_finite()) {
                    return Err(self.error_at(
                        &format!("{here}.force"),
                        format!("entry {j} is {}, must be finite (N)", f.force[j]),
                    ));
                }
                if k > 0 && f.t <= d.keyframes[k - 1].t {
                    return Err(self.error_at(
                        &format!("{here}.t"),
                        format!(
                            "is {} s, not after the keyframe before it ({} s)",
                            f.t,
                            d.keyframes[k - 1].t
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Each entry's link is a frame of the model that a joint moves.
    pub(crate) fn validate_disturbance_links(
        &self,
        frame_names: &[&str],
        moved: impl Fn(&str) -> bool,
    ) -> Result<(), ScenarioError> {
        for (i, d) in self.disturbances.iter().enumerate() {
            let field = format!("disturbances[{i}].link");
            if !frame_names.contains(&d.link.as_str()) {
                let near = dynamics::nearest_names(&d.link, frame_names.iter().copied());
                return Err(self.error_at(
                    &field,
                    format!(
                        "\"{}\" is not a link of the robot; nearest: {}",
                        d.link,
                        near.join(", ")
                    ),
                ));
            }
            if !moved(&d.link) {
                return Err(self.error_at(
                    &field,
                    format!(
                        "\"{}\" is fixed to the base: a force there moves no joint",
                        d.link
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn push(keys: &[(f64, f64)]) -> DisturbanceSpec {
        DisturbanceSpec {
            link: "right_l4".into(),
            point: [0.0; 3],
            keyframes: keys
                .iter()
                .map(|&(t, fx)| ForceKeyframe {
                    t,
                    force: [fx, 0.0, -fx],
                })
                .collect(),
        }
    }

    #[test]
    fn force_is_linear_between_keyframes_and_none_outside() {
        let d = push(&[(1.0, 10.0), (2.0, 30.0), (3.0, 30.0)]);
        assert_eq!(d.force_at(0.999), [0.0; 3]);
        assert_eq!(d.force_at(1.0), [10.0, 0.0, -10.0]);
        assert_eq!(d.force_at(1.5), [20.0, 0.0, -20.0]);
        assert_eq!(d.force_at(2.0), [30.0, 0.0, -30.0]);
        assert_eq!(d.force_at(3.0), [30.0, 0.0, -30.0]);
        assert_eq!(d.force_at(3.001), [0.0; 3]);
        // At a keyframe's time its value exactly (a per-tick export replays to the bit).
        let odd = push(&[(0.1, 0.1), (0.2, 0.7), (0.30000000000000004, 1.3)]);
        assert_eq!(odd.force_at(0.2)[0], 0.7);
        assert_eq!(odd.force_at(0.30000000000000004)[0], 1.3);
    }

    #[test]
    fn bad_keyframes_are_located() {
        let mut sc = Scenario::seed();
        sc.disturbances = vec![push(&[(1.0, 5.0), (0.5, 5.0)])];
        let e = sc.validate_disturbances().unwrap_err().to_string();
        assert!(e.contains("disturbances[0].keyframes[1].t"), "{e}");
        sc.disturbances = vec![push(&[(1.0, f64::NAN)])];
        let e = sc.validate_disturbances().unwrap_err().to_string();
        assert!(e.contains("disturbances[0].keyframes[0].force"), "{e}");
        sc.disturbances = vec![push(&[])];
        let e = sc.validate_disturbances().unwrap_err().to_string();
        assert!(
            e.contains("disturbances[0].keyframes") && e.contains("empty"),
            "{e}"
        );
    }
}
