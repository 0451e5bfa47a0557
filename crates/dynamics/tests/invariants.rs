//! Physics invariants over random states of random trees (chains and branching robots,
//! revolute, continuous and prismatic joints about arbitrary axes) and of the Sawyer.

mod common;

use common::*;
use dynamics::*;
use nalgebra::{DMatrix, Matrix6xX, Vector3};
use proptest::prelude::*;

fn tree_model(seed: u64, n: usize, branching: bool) -> Model {
    Model::from_urdf_str(&random_tree(seed, n, branching).urdf, "random.urdf", None).unwrap()
}

fn sawyer() -> Model {
    let mut m = Model::load("builtin:sawyer").unwrap();
    m.remove_body("head").unwrap();
    m
}

/// A fresh workspace, the generator (for further draws) and a random state: q within ±3,
/// v within ±2 (rad or m, per s).
fn random_case(model: &Model, seed: u64) -> (Data, rand::rngs::StdRng, Vec<f64>, Vec<f64>) {
    let mut r = rng(seed);
    let q = random_state(&mut r, model.dof(), 3.0);
    let v = random_state(&mut r, model.dof(), 2.0);
    (Data::new(model), r, q, v)
}

fn models_for(seed: u64) -> Vec<Model> {
    vec![
        tree_model(seed, 1 + (seed % 7) as usize, false),
        tree_model(seed + 1000, 2 + (seed % 9) as usize, true),
        sawyer(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite(seed in 0u64..10_000) {
        for model in models_for(seed) {
            let mut data = Data::new(&model);
            let mut r = rng(seed);
            let q = random_state(&mut r, model.dof(), 3.0);
            let m = mass_matrix(&model, &mut data, &q).clone();
            prop_assert!((&m - m.transpose()).amax() < 1e-14 * m.amax().max(1.0));
            let eig = m.clone().symmetric_eigenvalues();
            prop_assert!(eig.min() > 0.0, "eigenvalues {eig}");
        }
    }

    #[test]
    fn inverse_dynamics_undoes_forward_dynamics(seed in 0u64..10_000) {
        for model in models_for(seed) {
            let n = model.dof();
            let (mut data, mut r, q, v) = random_case(&model, seed);
            let tau = random_state(&mut r, n, 20.0);
            let fext: Vec<Wrench> = (0..n)
                .map(|_| {
                    let f = random_state(&mut r, 3, 10.0);
                    let p = random_state(&mut r, 3, 1.0);
                    Wrench::at_point(Vector3::from_column_slice(&f), Vector3::from_column_slice(&p))
                })
                .collect();
            for ext in [None, Some(fext.as_slice())] {
                let qdd: Vec<f64> = forward_dynamics(&model, &mut data, &q, &v, &tau, ext).iter().copied().collect();
                let back: Vec<f64> = inverse_dynamics(&model, &mut data, &q, &v, &qdd, ext).iter().copied().collect();
                prop_assert!(rel_err(&back, &tau) < 1e-9, "{back:?} vs {tau:?}");
            }
        }
    }

    #[test]
    fn rnea_equals_m_a_plus_c_v_plus_g(seed in 0u64..10_000) {
        for model in models_for(seed) {
            let n = model.dof();
            let (mut data, mut r, q, v) = random_case(&model, seed);
            let a = random_state(&mut r, n, 5.0);
            let m = mass_matrix(&model, &mut data, &q).clone();
            let c = velocity_product(&model, &mut data, &q, &v).clone();
            let g = gravity_torque(&model, &mut data, &q).clone();
            let sum = &m * nalgebra::DVector::from_column_slice(&a) + &c + &g;
            let id = inverse_dynamics(&model, &mut data, &q, &v, &a, None).clone();
            prop_assert!(rel_err(sum.as_slice(), id.as_slice()) < 1e-11);
            // The Coriolis matrix reproduces the velocity product.
            let cm = coriolis_matrix(&model, &mut data, &q, &v).clone();
            let cv = &cm * nalgebra::DVector::from_column_slice(&v);
            prop_assert!(rel_err(cv.as_slice(), c.as_slice()) < 1e-11);
            // Cᵀ v in O(n) is the matrix's transpose times v.
            let ctv = cm.transpose() * nalgebra::DVector::from_column_slice(&v);
            place_bodies(&model, &mut data, &q);
            let fast = coriolis_transpose_product_placed(&model, &mut data, &v).clone();
            prop_assert!(rel_err(fast.as_slice(), ctv.as_slice()) < 1e-11, "{fast} vs {ctv}");
            // Kinetic energy is ½ vᵀ M v.
            let ke = kinetic_energy(&model, &mut data, &q, &v);
            let vv = nalgebra::DVector::from_column_slice(&v);
            prop_assert!((ke - 0.5 * vv.dot(&(&m * &vv))).abs() < 1e-11 * ke.abs().max(1.0));
        }
    }

    #[test]
    fn mdot_minus_2c_is_skew_and_c_is_christoffel(seed in 0u64..10_000) {
        for model in models_for(seed) {
            let n = model.dof();
            let (mut data, _, q, v) = random_case(&model, seed);
            let eps = 1e-6;
            // ∂M/∂q_k by central differences.
            let dm: Vec<DMatrix<f64>> = (0..n).map(|k| {
                let mut qp = q.clone(); qp[k] += eps;
                let mut qm = q.clone(); qm[k] -= eps;
                let mp = mass_matrix(&model, &mut data, &qp).clone();
                let mm = mass_matrix(&model, &mut data, &qm).clone();
                (mp - mm) / (2.0 * eps)
            }).collect();
            let mut mdot = DMatrix::zeros(n, n);
            for k in 0..n { mdot += &dm[k] * v[k]; }
            let c = coriolis_matrix(&model, &mut data, &q, &v).clone();
            let s = &mdot - 2.0 * &c;
            let scale = mdot.amax().max(1.0);
            prop_assert!((&s + s.transpose()).amax() < 1e-6 * scale, "not skew: {}", &s + s.transpose());
            // Christoffel symbols of the first kind from ∂M/∂q.
            let mut expected = DMatrix::zeros(n, n);
            for i in 0..n { for j in 0..n { for k in 0..n {
                expected[(i, j)] += 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * v[k];
            }}}
            prop_assert!((&expected - &c).amax() < 1e-6 * scale, "C {c} expected {expected}");
            // Ṁ = C + Cᵀ, so the observer's Cᵀ v is Ṁ v − C v (Ṁ by the differences).
            let vv = nalgebra::DVector::from_column_slice(&v);
            let want = &mdot * &vv - &c * &vv;
            place_bodies(&model, &mut data, &q);
            let ctv = coriolis_transpose_product_placed(&model, &mut data, &v).clone();
            prop_assert!((&ctv - &want).amax() < 1e-6 * scale * vv.amax().max(1.0), "{ctv} vs {want}");
        }
    }

    #[test]
    fn jacobian_matches_finite_differences_of_kinematics(seed in 0u64..10_000) {
        for model in models_for(seed) {
            let n = model.dof();
            let mut data = Data::new(&model);
            let mut r = rng(seed);
            let q = random_state(&mut r, n, 3.0);
            let point = Vector3::from_column_slice(&random_state(&mut r, 3, 0.3));
            let mut jac = Matrix6xX::zeros(n);
            for frame in 0..model.frames().len() {
                frame_jacobian(&model, &mut data, &q, frame, &point, &mut jac);
                let eps = 1e-6;
                for k in 0..n {
                    let mut qp = q.clone(); qp[k] += eps;
                    let mut qm = q.clone(); qm[k] -= eps;
                    let pp = frame_pose_at(&model, &mut data, &qp, frame);
                    let pm = frame_pose_at(&model, &mut data, &qm, frame);
                    let dp = (pp.transform_point(&point) - pm.transform_point(&point)) / (2.0 * eps);
                    // ω from Ṙ Rᵀ.
                    let p0 = frame_pose_at(&model, &mut data, &q, frame);
                    let w = (pp.rotation - pm.rotation) / (2.0 * eps) * p0.rotation.transpose();
                    let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
                    let col = jac.column(k);
                    prop_assert!((Vector3::new(col[0], col[1], col[2]) - dp).norm() < 1e-7);
                    prop_assert!((Vector3::new(col[3], col[4], col[5]) - omega).norm() < 1e-7);
                }
            }
        }
    }

    #[test]
    fn gravity_is_gradient_of_potential_energy(seed in 0u64..10_000) {
        for model in models_for(seed) {
            let n = model.dof();
            let mut data = Data::new(&model);
            let mut r = rng(seed);
            let q = random_state(&mut r, n, 3.0);
            let g = gravity_torque(&model, &mut data, &q).clone();
            let eps = 1e-6;
            for k in 0..n {
                let mut qp = q.clone(); qp[k] += eps;
                let mut qm = q.clone(); qm[k] -= eps;
                let d = (potential_energy(&model, &mut data, &qp) - potential_energy(&model, &mut data, &qm)) / (2.0 * eps);
                prop_assert!((d - g[k]).abs() < 1e-6 * g.amax().max(1.0));
            }
        }
    }
}

/// Without torque, friction or contact the total energy stays constant along a trajectory
/// integrated with small RK4 steps.
#[test]
fn energy_is_conserved_in_free_motion() {
    for model in [tree_model(7, 6, true), sawyer()] {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut r = rng(3);
        let mut q = random_state(&mut r, n, 1.5);
        let mut v = random_state(&mut r, n, 1.0);
        let zero = vec![0.0; n];
        let energy = |data: &mut Data, q: &[f64], v: &[f64]| {
            kinetic_energy(&model, data, q, v) + potential_energy(&model, data, q)
        };
        let e0 = energy(&mut data, &q, &v);
        let dt = 1e-4;
        let mut fd = |q: &[f64], v: &[f64]| -> Vec<f64> {
            forward_dynamics(&model, &mut data, q, v, &zero, None)
                .iter()
                .copied()
                .collect()
        };
        for _ in 0..5000 {
            let k1a = fd(&q, &v);
            let q2: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * dt * v[i]).collect();
            let v2: Vec<f64> = (0..n).map(|i| v[i] + 0.5 * dt * k1a[i]).collect();
            let k2a = fd(&q2, &v2);
            let q3: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * dt * v2[i]).collect();
            let v3: Vec<f64> = (0..n).map(|i| v[i] + 0.5 * dt * k2a[i]).collect();
            let k3a = fd(&q3, &v3);
            let q4: Vec<f64> = (0..n).map(|i| q[i] + dt * v3[i]).collect();
            let v4: Vec<f64> = (0..n).map(|i| v[i] + dt * k3a[i]).collect();
            let k4a = fd(&q4, &v4);
            for i in 0..n {
                q[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                v[i] += dt / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
            }
        }
        let e1 = energy(&mut data, &q, &v);
        let swing = kinetic_energy(&model, &mut data, &q, &v).abs().max(1.0);
        assert!((e1 - e0).abs() < 1e-6 * swing, "energy {e0} -> {e1}");
    }
}

/// Fixed links are merged: the same robot written with a fixed link carrying mass and with
/// that mass lumped by hand into the moving link gives the same dynamics.
#[test]
fn fixed_link_masses_merge_into_the_moving_body() {
    let split = r#"<robot name="split">
      <link name="base"/>
      <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
      <link name="tool"><inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
      <joint name="tool_fixed" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz="0.5 0 0"/></joint>
    </robot>"#;
    // Lumped: mass 3, com at (2*0.2 + 1*0.5)/3 = 0.3; inertia about the com by parallel axes.
    let iyy = 0.02 + 2.0 * 0.1f64.powi(2) + 0.001 + 1.0 * 0.2f64.powi(2);
    let izz = iyy;
    let lumped = format!(
        r#"<robot name="lumped"><link name="base"/>
      <link name="arm"><inertial><origin xyz="0.3 0 0"/><mass value="3"/><inertia ixx="0.011" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
    </robot>"#
    );
    let a = Model::from_urdf_str(split, "split.urdf", None).unwrap();
    let b = Model::from_urdf_str(&lumped, "lumped.urdf", None).unwrap();
    assert_eq!(a.dof(), 1);
    assert!(a.frame_id("tool").is_some());
    let (mut da, mut db) = (Data::new(&a), Data::new(&b));
    for q in [-1.0, 0.3, 2.0] {
        let ga = gravity_torque(&a, &mut da, &[q])[0];
        let gb = gravity_torque(&b, &mut db, &[q])[0];
        assert!((ga - gb).abs() < 1e-12, "{ga} vs {gb}");
        let ma = mass_matrix(&a, &mut da, &[q])[(0, 0)];
        let mb = mass_matrix(&b, &mut db, &[q])[(0, 0)];
        assert!((ma - mb).abs() < 1e-12, "{ma} vs {mb}");
    }
    // A hand value: horizontal arm (q = 0), gravity torque = 3 kg * 0.3 m * 9.80665 about y.
    let g0 = gravity_torque(&a, &mut da, &[0.0])[0];
    assert!((g0.abs() - 3.0 * 0.3 * 9.80665).abs() < 1e-12, "{g0}");
    // Rotational inertia about the joint axis: Σ I_yy + m d².
    let expected = 0.02 + 2.0 * 0.04 + 0.001 + 1.0 * 0.25;
    assert!((mass_matrix(&a, &mut da, &[0.7])[(0, 0)] - expected).abs() < 1e-12);
}

/// Reusing the placements a frame query left gives the same accelerations.
#[test]
fn placement_reusing_variants_match_the_full_algorithms() {
    let model = sawyer();
    let mut data = Data::new(&model);
    let mut r = rng(11);
    let hand = model.frame_id("right_hand").unwrap();
    for _ in 0..20 {
        let q = random_state(&mut r, 7, 3.0);
        let v = random_state(&mut r, 7, 2.0);
        let tau = random_state(&mut r, 7, 20.0);
        let full: Vec<f64> = forward_dynamics(&model, &mut data, &q, &v, &tau, None)
            .iter()
            .copied()
            .collect();
        // Scramble the workspace with another state, then query the frame at q.
        let other = random_state(&mut r, 7, 3.0);
        mass_matrix(&model, &mut data, &other);
        frame_pose_at(&model, &mut data, &q, hand);
        let reused: Vec<f64> = forward_dynamics_from_placements(&model, &mut data, &v, &tau, None)
            .iter()
            .copied()
            .collect();
        assert_eq!(full, reused);
        // Likewise the Jacobian at a point of the hand.
        let point = Vector3::new(0.01, -0.02, 0.03);
        let mut direct = Matrix6xX::zeros(7);
        frame_jacobian(&model, &mut data, &q, hand, &point, &mut direct);
        mass_matrix(&model, &mut data, &other);
        frame_pose_at(&model, &mut data, &q, hand);
        let mut from_placements = Matrix6xX::zeros(7);
        frame_jacobian_from_placements(&model, &data, hand, &point, &mut from_placements);
        assert_eq!(direct, from_placements);
        // One placement shared by M, C, G and RNEA (a control tick's): each as its plain
        // form to the bit, whatever ran on the workspace before and in between.
        let a = random_state(&mut r, 7, 5.0);
        let m = mass_matrix(&model, &mut data, &q).clone();
        let c = coriolis_matrix(&model, &mut data, &q, &v).clone();
        let g = gravity_torque(&model, &mut data, &q).clone();
        let id = inverse_dynamics(&model, &mut data, &q, &v, &a, None).clone();
        mass_matrix(&model, &mut data, &other);
        place_bodies(&model, &mut data, &q);
        assert_eq!(&m, mass_matrix_placed(&model, &mut data));
        assert_eq!(&c, coriolis_matrix_placed(&model, &mut data, &v));
        assert_eq!(&g, gravity_torque_placed(&model, &mut data));
        assert_eq!(
            &id,
            inverse_dynamics_placed(&model, &mut data, &v, &a, None)
        );
        assert_eq!(&m, &data.mass_matrix);
    }
}
