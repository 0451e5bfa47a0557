//! `safetrack bench`: nanoseconds per call of each algorithm, the best of 20 passes over
//! 1000 random states (as MuJoCo's `testspeed` reports), printed as one JSON object.

use std::hint::black_box;

use anyhow::Result;
use dynamics::{Data, F64x4, Model};
use nalgebra::{Matrix6xX, Vector3};
use rand::{Rng, SeedableRng};
use serde_json::{Map, Value};

use super::model_args::ModelArgs;

#[derive(clap::Args, Debug)]
#[command(
    about = "Time the dynamics algorithms: ns per call, best of 20 passes over 1000 random states"
)]
pub struct Args {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Number of random states per pass.
    #[arg(long, default_value_t = 1000)]
    pub states: usize,
    /// Number of passes; the fastest is reported.
    #[arg(long, default_value_t = 20)]
    pub passes: usize,
}

/// A kernel on four states' lanes: (data, q, v, a).
type LaneKernel<'a> = dyn FnMut(&mut Data<F64x4>, &[F64x4], &[F64x4], &[F64x4]) + 'a;

struct States {
    q: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
}

/// Best-of-`passes` time per call of `f`, each pass once over all states, in ns.
fn time_per_call(states: &States, passes: usize, mut f: impl FnMut(&[f64], &[f64], &[f64])) -> f64 {
    let n = states.q.len();
    let mut k = 0;
    let ns = sim::bench::best_of(passes, n, || {
        f(&states.q[k], &states.v[k], &states.a[k]);
        k = if k + 1 == n { 0 } else { k + 1 };
    });
    (ns * 10.0).round() / 10.0
}

pub fn run(args: Args) -> Result<i32> {
    let model: Model = args.model.load()?;
    let n = model.dof();
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let mut draw = |s: f64| -> Vec<f64> { (0..n).map(|_| rng.random_range(-s..s)).collect() };
    let count = args.states.max(1);
    let states = States {
        q: (0..count).map(|_| draw(3.0)).collect(),
        v: (0..count).map(|_| draw(2.0)).collect(),
        a: (0..count).map(|_| draw(5.0)).collect(),
    };
    let passes = args.passes.max(1);
    let mut data = Data::new(&model);
    let mut jac = Matrix6xX::zeros(n);
    let tip = model.frames().len() - 1;
    let mut out = Map::new();
    let mut put = |key: &str, ns: f64| {
        out.insert(key.to_string(), Value::from(ns));
    };
    put(
        "rnea_ns",
        time_per_call(&states, passes, |q, v, a| {
            black_box(dynamics::inverse_dynamics(&model, &mut data, q, v, a, None));
        }),
    );
    put(
        "crba_ns",
        time_per_call(&states, passes, |q, _, _| {
            black_box(dynamics::mass_matrix(&model, &mut data, q));
        }),
    );
    put(
        "aba_ns",
        time_per_call(&states, passes, |q, v, a| {
            black_box(dynamics::forward_dynamics(&model, &mut data, q, v, a, None));
        }),
    );
    // The kernels for four states at once (SIMD lanes, the batched loop's), per state.
    let mut data4 = Data::<F64x4>::new(&model);
    let mut jac4 = Matrix6xX::from_element(n, F64x4::default());
    let lanes = |x: &[Vec<f64>], k: usize| -> Vec<F64x4> {
        (0..n)
            .map(|i| F64x4(std::array::from_fn(|l| x[(4 * k + l) % count][i])))
            .collect()
    };
    let groups = count.div_ceil(4);
    let packed: Vec<_> = (0..groups)
        .map(|k| {
            (
                lanes(&states.q, k),
                lanes(&states.v, k),
                lanes(&states.a, k),
            )
        })
        .collect();
    let mut per_state = |key: &str, f: &mut LaneKernel| {
        let mut g = 0;
        let ns = sim::bench::best_of(passes, groups, || {
            let (q, v, a) = &packed[g];
            f(&mut data4, q, v, a);
            g = if g + 1 == groups { 0 } else { g + 1 };
        });
        put(key, (ns / 4.0 * 10.0).round() / 10.0);
    };
    per_state("aba_batched_per_state_ns", &mut |d, q, v, a| {
        black_box(dynamics::batch::forward_dynamics_x4(&model, d, q, v, a));
    });
    per_state("rnea_batched_per_state_ns", &mut |d, q, v, a| {
        black_box(dynamics::batch::inverse_dynamics_x4(&model, d, q, v, a));
    });
    per_state("crba_batched_per_state_ns", &mut |d, q, _, _| {
        black_box(dynamics::batch::mass_matrix_x4(&model, d, q));
    });
    per_state("jacobian_batched_per_state_ns", &mut |d, q, _, _| {
        dynamics::batch::body_placements_x4(&model, d, q);
        dynamics::batch::frame_jacobian_from_placements_x4(
            &model,
            d,
            tip,
            &Vector3::zeros(),
            &mut jac4,
        );
        black_box(&jac4);
    });
    put(
        "gravity_ns",
        time_per_call(&states, passes, |q, _, _| {
            black_box(dynamics::gravity_torque(&model, &mut data, q));
        }),
    );
    put(
        "velocity_product_ns",
        time_per_call(&states, passes, |q, v, _| {
            black_box(dynamics::velocity_product(&model, &mut data, q, v));
        }),
    );
    put(
        "fk_ns",
        time_per_call(&states, passes, |q, _, _| {
            dynamics::forward_kinematics(&model, &mut data, q);
            black_box(&data.frame_pose);
        }),
    );
    put(
        "jacobian_ns",
        time_per_call(&states, passes, |q, _, _| {
            dynamics::frame_jacobian(&model, &mut data, q, tip, &Vector3::zeros(), &mut jac);
            black_box(&jac);
        }),
    );
    // The mass the arm presents at a point of the tip along a direction (power and force
    // limiting); target: at most 1.5 µs on the Sawyer.
    let (point, direction) = (Vector3::new(0.02, 0.0, 0.05), Vector3::new(0.3, -0.8, 0.5));
    put(
        "reflected_mass_ns",
        time_per_call(&states, passes, |q, _, _| {
            black_box(dynamics::reflected_mass(
                &model, &mut data, q, tip, &point, &direction,
            ));
        }),
    );
    // The loop's own costs, on the seed scenario (built-in Sawyer, wall in contact).
    let round = |ns: f64| (ns * 10.0).round() / 10.0;
    put(
        "plant_step_ns",
        round(sim::bench::plant_step_ns(passes, 2000)?),
    );
    // Four seed plants in lockstep (the batched loop of a sweep), per plant and step.
    put(
        "plant_step_batched_ns",
        round(sim::bench::plant_step_batched_ns(passes, 2000)?),
    );
    // Whole-arm contact: every link's shapes against three obstacles, one pressed on.
    put(
        "plant_step_all_links_ns",
        round(sim::bench::plant_step_all_links_ns(passes, 2000)?),
    );
    put(
        "control_tick_ns",
        round(sim::bench::control_tick_ns(passes, 2000)?),
    );
    // Power and force limiting on, three body regions near the arm; target: under 4 µs.
    put(
        "control_tick_pfl_ns",
        round(sim::bench::control_tick_pfl_ns(passes, 2000)?),
    );
    for (reaction, ns) in sim::bench::control_tick_by_reaction_ns(passes, 2000)? {
        put(&format!("control_tick_{reaction}_ns"), round(ns));
    }
    // Whole seed runs per second of one core, one after the other and four in lockstep.
    let (alone, lockstep) = sim::bench::seed_runs_per_core_s()?;
    put("seed_runs_per_core_s", (alone * 100.0).round() / 100.0);
    put(
        "seed_runs_per_core_s_batched",
        (lockstep * 100.0).round() / 100.0,
    );
    println!("{}", Value::Object(out));
    Ok(0)
}
