//! The preallocated workspace every algorithm writes into (Pinocchio's `Data`, MuJoCo's
//! `mjData`). Build one per model with [`Data::new`]; after that no algorithm allocates.

use nalgebra::{DMatrix, DVector};

use crate::model::Model;
use crate::spatial::{Inertia, Motion, Pose, Wrench};
use crate::sym6::{Sym6, Vec6};

#[derive(Clone, Debug)]
pub struct Data {
    /// World <- body pose of each moving body (after any algorithm).
    pub body_pose: Vec<Pose>,
    /// World <- frame pose of each frame (after `forward_kinematics`).
    pub frame_pose: Vec<Pose>,
    /// Joint motion subspace (unit joint twist) of each body, world frame, world origin.
    pub joint_motion: Vec<Motion>,
    /// Body inertia in the world frame about the world origin.
    pub world_inertia: Vec<Inertia>,
    /// Body twist and spatial acceleration (world frame, world origin).
    pub velocity: Vec<Motion>,
    pub acceleration: Vec<Motion>,
    /// Net body wrench from RNEA's forward pass, then subtree wrench after the backward pass.
    pub force: Vec<Wrench>,

    pub tau: DVector<f64>,
    pub gravity: DVector<f64>,
    pub velocity_product: DVector<f64>,
    pub ddq: DVector<f64>,
    pub mass_matrix: DMatrix<f64>,
    pub coriolis_matrix: DMatrix<f64>,
    /// Cᵀ(q, v) v (after `coriolis_transpose_product_placed`).
    pub coriolis_transpose_product: DVector<f64>,

    // ABA scratch.
    pub(crate) art_inertia: Vec<Sym6>,
    pub(crate) art_bias: Vec<Vec6>,
    pub(crate) u_force: Vec<Vec6>,
    pub(crate) d_inv: Vec<f64>,
    pub(crate) u_tau: Vec<f64>,
    pub(crate) bias_acc: Vec<Motion>,
    // Composite inertias for CRBA.
    pub(crate) composite: Vec<Inertia>,
    // Reflected mass: a Cholesky factor of M, Jᵀu and M⁻¹ Jᵀu.
    pub(crate) chol: DMatrix<f64>,
    pub(crate) rhs: DVector<f64>,
    pub(crate) sol: DVector<f64>,
    // Several reflected masses side by side: Jᵀu and M⁻¹ Jᵀu, lane-interleaved.
    pub(crate) lanes_w: Vec<f64>,
    pub(crate) lanes_y: Vec<f64>,
}

impl Data {
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        Data {
            body_pose: vec![Pose::IDENTITY; n],
            frame_pose: vec![Pose::IDENTITY; model.frames().len()],
            joint_motion: vec![Motion::ZERO; n],
            world_inertia: vec![Inertia::ZERO; n],
            velocity: vec![Motion::ZERO; n],
            acceleration: vec![Motion::ZERO; n],
            force: vec![Wrench::ZERO; n],
            tau: DVector::zeros(n),
            gravity: DVector::zeros(n),
            velocity_product: DVector::zeros(n),
            ddq: DVector::zeros(n),
            mass_matrix: DMatrix::zeros(n, n),
            coriolis_matrix: DMatrix::zeros(n, n),
            coriolis_transpose_product: DVector::zeros(n),
            art_inertia: vec![Sym6::ZERO; n],
            art_bias: vec![[0.0; 6]; n],
            u_force: vec![[0.0; 6]; n],
            d_inv: vec![0.0; n],
            u_tau: vec![0.0; n],
            bias_acc: vec![Motion::ZERO; n],
            composite: vec![Inertia::ZERO; n],
            chol: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
            sol: DVector::zeros(n),
            lanes_w: vec![0.0; n * crate::reflected::LANES],
            lanes_y: vec![0.0; n * crate::reflected::LANES],
        }
    }
}
