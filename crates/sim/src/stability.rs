//! What can be told about a run before it starts: whether the integrator can hold the
//! contact at all, how much work the run is, and which values look wrong. And, after a run
//! diverged, the likely cause.
//!
//! The contact seen along its normal is a mass–spring–damper `m ẍ + c ẋ + k x = 0`, m the
//! effective mass of the arm at the contact point (`1 / nᵀ J M⁻¹ Jᵀ n`). Its eigenvalues
//! `λ = (−c ± √(c² − 4km)) / 2m` must lie in the integrator's stability region at the step
//! `h = period / substeps`: for RK4 that region reaches |hλ| ≈ 2.8 along both axes, for
//! semi-implicit Euler `hω < 2` and `hc/m < 2`. Past that bound the contact blows up for
//! certain once it happens; the check takes the smallest effective mass along the path.

use control::{Desired, Quintic};
use dynamics::{Data, Model};
use nalgebra::{DVector, Matrix6xX, Vector3};

use crate::integrator::Integrator;
use crate::scenario::{Scenario, ScenarioError};

/// |hλ| a scheme tolerates, a little inside its stability boundary.
fn stability_radius(integrator: Integrator) -> f64 {
    match integrator {
        Integrator::Rk4 => 2.5,
        Integrator::SemiImplicitEuler => 1.9,
    }
}

/// Integrator steps per second of simulated time a 7-joint arm costs, for time estimates:
/// about 4 µs per RK4 step with the contact (`safetrack bench`, `plant_step_ns`).
const SECONDS_PER_STEP: f64 = 4e-6;

/// The contact's fastest mode and the step it needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactMode {
    /// Smallest effective mass at the contact point along the normal (kg).
    pub effective_mass: f64,
    /// Largest |λ| of the spring–damper at that mass (1/s).
    pub rate: f64,
    /// Whether the damping (rather than the spring) sets that rate.
    pub damping_bound: bool,
}

impl ContactMode {
    /// The longest stable integrator step (s).
    pub fn max_step(&self, integrator: Integrator) -> f64 {
        stability_radius(integrator) / self.rate
    }
}

/// `1 / nᵀ J M⁻¹ Jᵀ n` (kg) at `q`, J the linear Jacobian of `point` (in the contact
/// frame), n the unit normal; infinite where the arm cannot move along n at all.
fn effective_mass(model: &Model, data: &mut Data, q: &[f64], sc: &Scenario) -> Option<f64> {
    let frame = model.frame_id(&sc.contact.frame)?;
    let n = Vector3::from(sc.obstacle.normal).normalize();
    let pose = dynamics::frame_pose_at(model, data, q, frame);
    let centre = pose.transform_point(&Vector3::from(sc.contact.offset));
    let local = pose
        .inverse()
        .transform_point(&(centre - n * sc.contact.radius));
    let mut jac = Matrix6xX::zeros(model.dof());
    dynamics::frame_jacobian(model, data, q, frame, &local, &mut jac);
    let jn = DVector::from_iterator(
        model.dof(),
        (0..model.dof()).map(|j| n.dot(&Vector3::new(jac[(0, j)], jac[(1, j)], jac[(2, j)]))),
    );
    let m = dynamics::mass_matrix(model, data, q).clone();
    let x = m.cholesky()?.solve(&jn);
    let inverse = jn.dot(&x);
    (inverse > 0.0).then(|| 1.0 / inverse)
}

/// The contact's fastest mode over the path from q0 to q1 (11 samples), or `None` when the
/// contact has no stiffness and no damping (or cannot move along the normal).
pub fn contact_mode(model: &Model, sc: &Scenario) -> Option<ContactMode> {
    let (k, c) = (sc.contact.stiffness, sc.contact.damping);
    if k <= 0.0 && c <= 0.0 {
        return None;
    }
    let t = &sc.trajectory;
    let path = Quintic::new(&t.q0, &t.q1, 0.0, 1.0).ok()?;
    let mut data = Data::new(model);
    let mut desired = Desired::zeros(model.dof());
    let m = (0..=10)
        .filter_map(|i| {
            path.path(f64::from(i) / 10.0, &mut desired);
            effective_mass(model, &mut data, &desired.q, sc)
        })
        .fold(f64::INFINITY, f64::min);
    if !m.is_finite() {
        return None;
    }
    // Largest |λ| of m s² + c s + k: for c² ≥ 4km the fast real root, else √(k/m).
    let disc = c * c - 4.0 * k * m;
    let (rate, damping_bound) = if disc >= 0.0 {
        ((c + disc.sqrt()) / (2.0 * m), true)
    } else {
        ((k / m).sqrt(), false)
    };
    Some(ContactMode {
        effective_mass: m,
        rate,
        damping_bound,
    })
}

/// Refuses, before running, what cannot run: a contact the integrator cannot hold at this
/// step, or more integrator steps than `simulation.max_steps`.
pub fn check_before_run(model: &Model, sc: &Scenario) -> Result<(), ScenarioError> {
    let m = &sc.simulation;
    let h = sc.controller.period / f64::from(m.substeps);
    let ticks = (m.duration / sc.controller.period).round();
    let steps = ticks * f64::from(m.substeps);
    if steps > m.max_steps {
        return Err(sc.error_at(
            "simulation.substeps",
            format!(
                "the run needs {steps:.3e} integrator steps (duration / period × substeps), \
                 about {:.0} s of computing, more than simulation.max_steps = {:.3e}; \
                 raise it with --set simulation.max_steps={steps:.0} if that is meant",
                steps * SECONDS_PER_STEP,
                m.max_steps
            ),
        ));
    }
    if let Some(mode) = contact_mode(model, sc) {
        let max_step = mode.max_step(m.integrator);
        if h > max_step {
            let (field, value, unit) = if mode.damping_bound {
                ("contact.damping", sc.contact.damping, "N·s/m")
            } else {
                ("contact.stiffness", sc.contact.stiffness, "N/m")
            };
            let substeps = (sc.controller.period / max_step).ceil();
            let needs = format!(
                "{value:e} {unit} at the contact's effective mass of {:.3} kg needs \
                 integrator steps below {max_step:.2e} s, but the step is {h:.2e} s \
                 (controller.period / simulation.substeps): the contact would blow up",
                mode.effective_mass
            );
            // The most substeps the work limit (and the u32 field) allows: past it, no
            // substeps can hold this contact, and asking for them would be a number to
            // copy that is then refused as too much work.
            let most = (m.max_steps / ticks.max(1.0))
                .floor()
                .min(f64::from(u32::MAX));
            if substeps <= most {
                return Err(sc.error_at(
                    field,
                    format!("{needs}; set simulation.substeps to at least {substeps:.0}"),
                ));
            }
            let held = held_at(
                &mode,
                sc,
                sc.controller.period / most.max(1.0),
                m.integrator,
            );
            return Err(sc.error_at(
                field,
                format!(
                    "{needs}, and no simulation.substeps within simulation.max_steps = \
                     {:.3e} can hold it (it would take {substeps:.3e}, the most is {most:.0}); \
                     at {most:.0} substeps the contact holds a {field} of up to {held:.3e} {unit}",
                    m.max_steps
                ),
            ));
        }
    }
    Ok(())
}

/// The largest stiffness (or damping, when the damping sets the rate) the integrator
/// holds at step `h` (s), the other coefficient as given: the rate `R = radius / h` (1/s)
/// is `√(k/m)` for the spring, so `k = m R²`; for the damping, R a root of
/// `m R² − c R + k = 0`, so `c = m R + k / R`.
fn held_at(mode: &ContactMode, sc: &Scenario, h: f64, integrator: Integrator) -> f64 {
    let rate = stability_radius(integrator) / h;
    let m = mode.effective_mass;
    if mode.damping_bound {
        m * rate + sc.contact.stiffness / rate
    } else {
        m * rate * rate
    }
}

/// Values that run but look wrong, one line each: start or goal outside the joint limits,
/// (a start inside an obstacle is `Simulation::warnings`' too, from the contact state).
pub fn warnings(model: &Model, sc: &Scenario) -> Vec<String> {
    let mut out = Vec::new();
    for (field, q) in [
        ("trajectory.q0", &sc.trajectory.q0),
        ("trajectory.q1", &sc.trajectory.q1),
    ] {
        for (j, (joint, v)) in model.joints().zip(q).enumerate() {
            if *v < joint.lower || *v > joint.upper {
                out.push(format!(
                    "{}: {field}[{j}] = {v} rad is outside the limits of joint {} [{}, {}]",
                    sc.source_name(),
                    joint.name,
                    joint.lower,
                    joint.upper
                ));
            }
        }
    }
    out
}

/// The likely cause of a divergence, from the scenario's numbers: the contact at its step,
/// the controller's gains at its period, or the magnitudes involved.
pub fn likely_cause(model: &Model, sc: &Scenario) -> String {
    let c = &sc.controller;
    let h = c.period / f64::from(sc.simulation.substeps);
    if let Some(mode) = contact_mode(model, sc) {
        let max_step = mode.max_step(sc.simulation.integrator);
        if h > 0.5 * max_step {
            return format!(
                "likely cause: the integrator step {h:.2e} s is near or past the {max_step:.2e} \
                 s the contact (k = {:e} N/m, c = {:e} N·s/m, effective mass {:.3} kg) \
                 allows; set simulation.substeps to at least {:.0}",
                sc.contact.stiffness,
                sc.contact.damping,
                mode.effective_mass,
                (2.0 * c.period / max_step).ceil()
            );
        }
    }
    let wn_dt = c.natural_frequency * c.period;
    let kd_dt = 2.0 * c.damping_ratio * wn_dt;
    if kd_dt > 1.0 && wn_dt <= 0.2 {
        return format!(
            "likely cause: the controller's Kd × period = 2 ζ ωn Δt = {kd_dt:.3e} (ζ = \
             controller.damping_ratio = {}): the damping term overshoots within one {:.1} ms \
             hold; keep 2 ζ ωn Δt below 1",
            c.damping_ratio,
            c.period * 1e3
        );
    }
    if sc.contact.friction > 10.0 {
        return format!(
            "likely cause: contact.friction μ = {:e}: a friction force that large is stiffer \
             than the integrator step can follow (no material has μ above a few)",
            sc.contact.friction
        );
    }
    if wn_dt > 0.2 {
        return format!(
            "likely cause: controller.natural_frequency × period = {wn_dt:.3}: a {:.1} ms \
             zero-order hold cannot hold gains this high; lower the gains or the period",
            c.period * 1e3
        );
    }
    format!(
        "likely cause: a magnitude the integrator step ({h:.2e} s) cannot follow; check \
         robot.gravity, plant.payload_mass, trajectory.q0/q1 and the friction and contact \
         values"
    )
}
