//! Power and force limiting before the touch (ISO/TS 15066; Haddadin et al., "On making
//! robots understand safety", IJRR 2012, the Safe Motion Unit): a cap on the time-stamp
//! rate fs so that every robot point approaching a body-region obstacle arrives no faster
//! than the permissible speed there.
//!
//! Each tick, at the measured q, for each body-region obstacle and each link within
//! `pfl.reach`: the nearest pair (gap d, the point x on the link, the unit normal n
//! pushing the link away), the closing direction u = −n, the robot's reflected mass
//! m_R(q, x, u), the permissible speed v_max = F_T / √(μ K) of the region's body model
//! (ISO/TS 15066 Annex A: μ = (1/m_R + 1/m_H)⁻¹, F_T the transient limit), and the speed
//! allowed at that gap, [`braking_speed`]: what the arm can still slow from to v_max at
//! contact, running on for the latency T and then braking at a. The nominal path moves x towards the
//! obstacle at c₁ = u · J(q) q'(s) per unit fs (the desired speed scales with fs), so
//! fs ≤ v_allow / c₁. The cap is the least over every such pair, in [0, 1]; it goes into
//! the scaling law as its target's upper bound, so the second-order law smooths it.
//!
//! The controller is taken to know where the body regions are (a workspace model or a
//! person tracker): the obstacles are where the plant's world has them, and `pfl.margin`
//! stands for the tracker's error. The obstacle's own motion is not anticipated. One mass
//! matrix factorisation per tick serves every pair; the placement of the bodies and M(q)
//! are the tick's, shared with the momentum observer and the controller; nothing is
//! allocated per tick.

use dynamics::{Data, Model};
use nalgebra::Vector3;

use crate::collision::CollisionWorld;
use crate::iso::BodyModel;
use crate::scenario::PflSpec;

/// One body-region obstacle's figures of a tick, at the pair that limits fs most (or the
/// nearest one when none limits): all `NaN` when no link is within reach.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PflSample {
    /// Gap (m) between the obstacle and the robot's nearest point.
    pub gap: f64,
    /// Speed (m/s) at which that point closes on the obstacle, at the measured q̇.
    pub approach_speed: f64,
    /// The robot's reflected mass there along the closing direction (kg).
    pub reflected_mass: f64,
    /// The permissible speed at contact by the region's body model (m/s).
    pub permissible_speed: f64,
    /// The approach speed allowed at this gap by the braking curve (m/s).
    pub allowed_speed: f64,
    /// The body of the robot's point (the index of the joint moving it).
    pub body: Option<usize>,
}

impl PflSample {
    pub const NONE: PflSample = PflSample {
        gap: f64::NAN,
        approach_speed: f64::NAN,
        reflected_mass: f64::NAN,
        permissible_speed: f64::NAN,
        allowed_speed: f64::NAN,
        body: None,
    };
}

struct Target {
    /// Index in the world's obstacles.
    obstacle: usize,
    body: BodyModel,
    /// Transient force limit (N).
    limit: f64,
}

/// The speed limiter of one run; see the module's documentation.
pub struct Pfl {
    spec: PflSpec,
    model: Model,
    world: CollisionWorld,
    targets: Vec<Target>,
    samples: Vec<PflSample>,
    cap: f64,
    /// Per target and body (target-major), the lower bound of the body's cap this tick
    /// (a workspace).
    lower: Vec<f64>,
    /// Per body, its speed bound this tick ([`Pfl::speed_bound`]; a workspace).
    speed: Vec<f64>,
    /// Per target, its nearest body this tick and that body's pair (point (m, world), unit
    /// normal pushing the link away, gap (m)), queried before the others (a workspace).
    nearest: Vec<(Option<usize>, Option<Pair>)>,
    /// The nearest pairs' (body, point, closing direction) and their reflected masses
    /// (kg), solved side by side (workspaces).
    batch: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
    masses: Vec<f64>,
}

/// A nearest pair: the point on the link (m, world), the unit normal pushing the link
/// away from the obstacle, the gap (m).
type Pair = (Vector3<f64>, Vector3<f64>, f64);

impl Pfl {
    /// The limiter on the controller's `model` and a copy of the run's collision `world`;
    /// its targets are the world's obstacles with a body model. It follows their approach
    /// whether or not `spec` limits the speed; `None` when there is nothing to follow and
    /// nothing to limit.
    pub fn new(spec: &PflSpec, model: &Model, world: &CollisionWorld) -> Option<Pfl> {
        let targets: Vec<Target> = world
            .obstacles
            .iter()
            .enumerate()
            .filter_map(|(i, o)| {
                Some(Target {
                    obstacle: i,
                    body: o.body_model?,
                    limit: o.region.transient_limit()?,
                })
            })
            .collect();
        if targets.is_empty() && !spec.enabled {
            return None;
        }
        Some(Pfl {
            spec: spec.clone(),
            model: model.clone(),
            world: world.clone(),
            samples: vec![PflSample::NONE; targets.len()],
            cap: 1.0,
            lower: vec![f64::INFINITY; targets.len() * model.dof()],
            speed: vec![0.0; model.dof()],
            nearest: vec![(None, None); targets.len()],
            batch: Vec::with_capacity(targets.len()),
            masses: vec![f64::NAN; targets.len()],
            targets,
        })
    }

    /// Whether `[pfl]` limits the speed (else the limiter only follows the approach).
    pub fn limiting(&self) -> bool {
        self.spec.enabled
    }

    /// The names of the obstacles judged, in the order of [`Pfl::samples`].
    pub fn target_names(&self) -> impl Iterator<Item = &str> {
        self.targets
            .iter()
            .map(|t| self.world.obstacles[t.obstacle].name.as_str())
    }

    /// The last tick's figures, one per target.
    pub fn samples(&self) -> &[PflSample] {
        &self.samples
    }

    /// The last cap on fs.
    pub fn last_cap(&self) -> f64 {
        self.cap
    }

    /// Back to the start of a run.
    pub fn reset(&mut self) {
        self.samples.fill(PflSample::NONE);
        self.cap = 1.0;
    }

    /// For body `b`: an upper bound of the speed (m/s per unit fs) at which the path moves
    /// any point of its shapes' bounding spheres, |v(c)| + |ω| r (0 with no shape). The
    /// same against every obstacle.
    fn speed_bound(&self, data: &Data, b: usize, path: &[f64]) -> f64 {
        let model = &self.model;
        let mut v_ub: f64 = 0.0;
        // The body's angular speed |ω| (rad/s per unit fs), the same for all its shapes.
        let mut w = Vector3::zeros();
        let mut j = Some(b);
        while let Some(i) = j {
            w += data.joint_motion[i].ang * path[i];
            j = model.parent(i);
        }
        let w = w.norm();
        for (c, r) in self.world.bounding_spheres(b) {
            let mut v = Vector3::zeros();
            let mut j = Some(b);
            while let Some(i) = j {
                v += data.joint_motion[i].point_velocity(c) * path[i];
                j = model.parent(i);
            }
            v_ub = v_ub.max(v.norm() + w * r);
        }
        v_ub
    }

    /// For target `k`: each body's lower bound of its cap into `lower` (the permissible
    /// speed is at least F_T / √(m_H K), as μ < m_H, and with the gap's lower bound and
    /// the path's speed bound at the body's bounding spheres the cap is at least the
    /// braking speed there over that speed), and the body nearest by the gap's bound
    /// within reach.
    fn bound_target(&mut self, k: usize) -> Option<usize> {
        let t = &self.targets[k];
        let v_floor = t.limit / (t.body.mass * t.body.stiffness).sqrt();
        let dof = self.model.dof();
        let lower = &mut self.lower[k * dof..(k + 1) * dof];
        self.world.gap_bounds(t.obstacle, lower);
        let mut nearest_lb = f64::INFINITY;
        let mut nearest_body = None;
        for b in 0..dof {
            // The gap's lower bound, then in its place the cap's.
            let (lb, v_ub) = (lower[b], self.speed[b]);
            lower[b] = if lb > self.spec.reach {
                f64::INFINITY
            } else {
                let floor = braking_speed(
                    v_floor,
                    (lb - self.spec.margin).max(0.0),
                    self.spec.deceleration,
                    self.spec.latency,
                );
                if v_ub > 0.0 {
                    floor / v_ub
                } else {
                    f64::INFINITY
                }
            };
            if lb <= self.spec.reach && lb < nearest_lb {
                nearest_lb = lb;
                nearest_body = Some(b);
            }
        }
        nearest_body
    }

    /// The cap on fs for this tick at the measured state: `placed` holds, on the
    /// limiter's model, the bodies placed at the measured q ([`dynamics::place_bodies`])
    /// and M(q) ([`dynamics::mass_matrix_placed`]), the tick's one placement; `qdot` the
    /// measured joint speeds (rad/s), `path` = q'(s) the path's tangent (rad per second of
    /// time stamp) at the current s, `scene` (the plant's world) where the obstacles are.
    /// Writes M's Cholesky factor into `placed` when a pair needs a reflected mass.
    pub fn cap(
        &mut self,
        placed: &mut Data,
        qdot: &[f64],
        path: &[f64],
        scene: &CollisionWorld,
    ) -> f64 {
        self.world.copy_obstacle_poses(scene);
        let dof = self.model.dof();
        let reach = self.spec.reach;
        let mut factored = false;
        let mut cap = f64::INFINITY;
        self.world.place_links(placed);
        // Each body's speed bound is the same against every obstacle: once per tick.
        for b in 0..dof {
            self.speed[b] = self.speed_bound(placed, b, path);
        }
        // A body that cannot bring the cap below 1 (or below its obstacle's least so far)
        // skips the exact distance query, all but each obstacle's nearest one (whose
        // figures are logged). Those nearest pairs are queried first, for every obstacle,
        // and their reflected masses solved side by side; a query touches only its own
        // pair's warm start, so the order of the queries changes nothing.
        self.batch.clear();
        for k in 0..self.targets.len() {
            let nearest = self.bound_target(k);
            let obstacle = self.targets[k].obstacle;
            let pair = nearest.and_then(|b| self.world.nearest_pair(b, obstacle, reach));
            if let (Some(b), Some((x, n, _))) = (nearest, pair) {
                self.batch.push((b, x, -n));
            }
            self.nearest[k] = (nearest, pair);
        }
        if !self.batch.is_empty() {
            // M(q) is the tick's: only its factor.
            factored = dynamics::factor_placed_mass_matrix(placed);
            if !factored {
                return 1.0;
            }
            let masses = &mut self.masses[..self.batch.len()];
            dynamics::reflected_masses_factored(&self.model, placed, &self.batch, masses);
        }
        let mut solved = self.masses.iter().copied();
        for k in 0..self.targets.len() {
            let (obstacle, limit, body) = {
                let t = &self.targets[k];
                (t.obstacle, t.limit, t.body)
            };
            let (nearest_body, nearest_pair) = self.nearest[k];
            let mut best = PflSample::NONE;
            let mut best_cap = f64::INFINITY;
            for b in 0..dof {
                let (pair, m_r) = if Some(b) == nearest_body {
                    // Its mass was solved above when it has a pair.
                    (nearest_pair, nearest_pair.and_then(|_| solved.next()))
                } else if self.lower[k * dof + b] >= best_cap.min(1.0) {
                    continue;
                } else {
                    (self.world.nearest_pair(b, obstacle, reach), None)
                };
                let Some((x, n, gap)) = pair else {
                    continue;
                };
                let u = -n;
                let (mut closing_path, mut closing_now) = (0.0, 0.0);
                let mut j = Some(b);
                while let Some(i) = j {
                    let along = placed.joint_motion[i].point_velocity(&x).dot(&u);
                    closing_path += along * path[i];
                    closing_now += along * qdot[i];
                    j = self.model.parent(i);
                }
                let m_r = match m_r {
                    Some(m_r) => m_r,
                    None => {
                        if !factored {
                            factored = dynamics::factor_placed_mass_matrix(placed);
                            if !factored {
                                return 1.0;
                            }
                        }
                        dynamics::reflected_mass_factored(&self.model, placed, b, &x, &u)
                    }
                };
                let v_max = if m_r.is_finite() {
                    body.permissible_speed(m_r, limit)
                } else {
                    // No joint moves the point towards the obstacle: it cannot be hit here.
                    f64::INFINITY
                };
                let allowed = braking_speed(
                    v_max,
                    (gap - self.spec.margin).max(0.0),
                    self.spec.deceleration,
                    self.spec.latency,
                );
                let pair_cap = if closing_path > 1e-12 {
                    allowed / closing_path
                } else {
                    f64::INFINITY
                };
                // The pair that limits most; while none limits, the nearest.
                let better = pair_cap < best_cap
                    || (pair_cap.is_infinite()
                        && best_cap.is_infinite()
                        && (best.gap.is_nan() || gap < best.gap));
                if better {
                    best_cap = pair_cap;
                    best = PflSample {
                        gap,
                        approach_speed: closing_now,
                        reflected_mass: m_r,
                        permissible_speed: v_max,
                        allowed_speed: allowed,
                        body: Some(b),
                    };
                }
            }
            self.samples[k] = best;
            cap = cap.min(best_cap);
        }
        self.cap = cap.clamp(0.0, 1.0);
        self.cap
    }
}

/// The approach speed (m/s) allowed at a gap `d` (m): the v from which the arm, running on
/// for `latency` T (s) and then braking at `deceleration` a (m/s²), arrives at `v_max`:
/// v T + (v² − v_max²) / (2a) = d, so v = −aT + √((aT)² + v_max² + 2ad). It grows with
/// the gap; at d = 0 it is below v_max (the arm still runs on for T there), and with no
/// latency it is the braking parabola √(v_max² + 2ad).
pub fn braking_speed(v_max: f64, d: f64, deceleration: f64, latency: f64) -> f64 {
    let at = deceleration * latency;
    -at + (at * at + v_max * v_max + 2.0 * deceleration * d).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The curve by hand: v_max 1 m/s, a = 2 m/s², T = 0.1 s: at
    /// d = 0.35 m, v = −0.2 + √(0.04 + 1 + 1.4) = 1.362 m/s, and running 0.1 s at it
    /// (0.136 m) then braking to 1 m/s ((1.855 − 1) / 4 = 0.214 m) covers the 0.35 m.
    #[test]
    fn the_braking_curve_arrives_at_the_permissible_speed() {
        assert!(braking_speed(1.0, 0.0, 2.0, 0.1) < 1.0);
        assert!((braking_speed(1.0, 0.0, 2.0, 0.0) - 1.0).abs() < 1e-12);
        let v = braking_speed(1.0, 0.35, 2.0, 0.1);
        assert!((v - (-0.2 + 2.44f64.sqrt())).abs() < 1e-12);
        assert!((v * 0.1 + (v * v - 1.0) / 4.0 - 0.35).abs() < 1e-12);
        // No latency: the plain braking parabola √(v_max² + 2ad).
        assert!((braking_speed(1.0, 0.35, 2.0, 0.0) - 2.4f64.sqrt()).abs() < 1e-12);
        assert!(braking_speed(0.0, 0.0, 2.0, 0.1).abs() < 1e-12);
    }
}
