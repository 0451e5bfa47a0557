//! Criterion benchmarks of the dynamics algorithms on the head-less Sawyer, for development.
//! `safetrack bench` reports the same algorithms as one JSON object.

use criterion::{criterion_group, criterion_main, Criterion};
use dynamics::{Data, Model};
use nalgebra::{Matrix6xX, Vector3};
use std::hint::black_box;

fn sawyer() -> Model {
    let mut m = Model::load("builtin:sawyer").expect("builtin model");
    m.remove_body("head").expect("head exists");
    m
}

fn bench(c: &mut Criterion) {
    let model = sawyer();
    let mut data = Data::new(&model);
    let q = [0.1, -1.18, 0.3, 2.18, -0.2, -1.0008, 3.3161];
    let v = [0.5, -0.4, 0.3, 0.2, -0.6, 0.7, -0.1];
    let a = [1.0, -2.0, 0.5, 0.3, -1.5, 2.0, 0.7];
    let mut jac = Matrix6xX::zeros(model.dof());
    let hand = model.frame_id("right_hand").expect("right_hand frame");
    c.bench_function("rnea", |b| {
        b.iter(|| {
            black_box(dynamics::inverse_dynamics(
                &model, &mut data, &q, &v, &a, None,
            ));
        })
    });
    c.bench_function("crba", |b| {
        b.iter(|| {
            black_box(dynamics::mass_matrix(&model, &mut data, &q));
        })
    });
    c.bench_function("aba", |b| {
        b.iter(|| {
            black_box(dynamics::forward_dynamics(
                &model, &mut data, &q, &v, &a, None,
            ));
        })
    });
    c.bench_function("gravity", |b| {
        b.iter(|| {
            black_box(dynamics::gravity_torque(&model, &mut data, &q));
        })
    });
    c.bench_function("velocity_product", |b| {
        b.iter(|| {
            black_box(dynamics::velocity_product(&model, &mut data, &q, &v));
        })
    });
    c.bench_function("coriolis_matrix", |b| {
        b.iter(|| {
            black_box(dynamics::coriolis_matrix(&model, &mut data, &q, &v));
        })
    });
    c.bench_function("reflected_mass", |b| {
        let (p, u) = (Vector3::new(0.02, 0.0, 0.05), Vector3::new(0.3, -0.8, 0.5));
        b.iter(|| {
            black_box(dynamics::reflected_mass(
                &model, &mut data, &q, hand, &p, &u,
            ))
        })
    });
    c.bench_function("frame_jacobian", |b| {
        b.iter(|| {
            dynamics::frame_jacobian(&model, &mut data, &q, hand, &Vector3::zeros(), &mut jac);
            black_box(&jac);
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
