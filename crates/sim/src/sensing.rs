//! Sensing: what the controller sees of the plant. Joint encoders read the true state plus
//! seeded Gaussian noise (`[sensors]`); nothing else of the plant reaches the controller.

use crate::noise::Gaussian;
use crate::scenario;

/// The measured joint state of one tick (rad, rad/s, model joint order).
#[derive(Clone, Copy, Debug)]
pub struct Measured<'a> {
    pub q: &'a [f64],
    pub qdot: &'a [f64],
}

#[derive(Clone, Debug)]
pub struct Sensing {
    noise: Gaussian,
    /// Standard deviations of the position (rad) and velocity (rad/s) noise.
    position_noise: f64,
    velocity_noise: f64,
    q: Vec<f64>,
    qdot: Vec<f64>,
}

impl Sensing {
    pub fn new(spec: &scenario::Sensors, dof: usize) -> Self {
        Self {
            noise: Gaussian::new(spec.seed),
            position_noise: spec.position_noise,
            velocity_noise: spec.velocity_noise,
            q: vec![0.0; dof],
            qdot: vec![0.0; dof],
        }
    }

    /// Back to the first sample of the noise sequence.
    pub fn reset(&mut self) {
        self.noise.reset();
    }

    /// Reads the true state `q` (rad), `qdot` (rad/s): all position samples are drawn
    /// before the velocity samples, one per joint, so a run is reproducible from its seed.
    pub fn measure(&mut self, q: &[f64], qdot: &[f64]) -> Measured<'_> {
        self.q.copy_from_slice(q);
        self.qdot.copy_from_slice(qdot);
        if self.position_noise > 0.0 {
            for q in &mut self.q {
                *q += self.position_noise * self.noise.sample();
            }
        }
        if self.velocity_noise > 0.0 {
            for v in &mut self.qdot {
                *v += self.velocity_noise * self.noise.sample();
            }
        }
        self.last()
    }

    /// The last measurement.
    pub fn last(&self) -> Measured<'_> {
        Measured {
            q: &self.q,
            qdot: &self.qdot,
        }
    }
}
