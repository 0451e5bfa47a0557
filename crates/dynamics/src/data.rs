//! The preallocated workspace every algorithm writes into (Pinocchio's `Data`, MuJoCo's
//! `mjData`). Build one per model with [`Data::new`]; after that no algorithm allocates.

use nalgebra::{DMatrix, DVector};

use crate::lane::Lane;
use crate::model::Model;
use crate::spatial::{Inertia, Motion, Pose, Wrench};
use crate::sym6::{Sym6, Vec6};

///
/// `T` is `f64`, or [`crate::F64x4`] for four states of one robot side by side (the
/// placements and ABA run on it; see [`crate::Lane`]).
#[derive(Clone, Debug)]
pub struct Data<T: Lane = f64> {
    /// World <- body pose of each moving body (after any algorithm).
    pub body_pose: Vec<Pose<T>>,
    /// World <- frame pose of each frame (after `forward_kinematics`).
    pub frame_pose: Vec<Pose<T>>,
    /// Joint motion subspace (unit joint twist) of each body, world frame, world origin.
    pub joint_motion: Vec<Motion<T>>,
    /// Body inertia in the world frame about the world origin.
    pub world_inertia: Vec<Inertia<T>>,
    /// Body twist and spatial acceleration (world frame, world origin).
    pub velocity: Vec<Motion<T>>,
    pub acceleration: Vec<Motion<T>>,
    /// Net body wrench from RNEA's forward pass, then subtree wrench after the backward pass.
    pub force: Vec<Wrench<T>>,

    pub tau: DVector<T>,
    pub gravity: DVector<T>,
    pub velocity_product: DVector<T>,
    pub ddq: DVector<T>,
    pub mass_matrix: DMatrix<T>,
    pub coriolis_matrix: DMatrix<T>,
    /// Cᵀ(q, v) v (after `coriolis_transpose_product_placed`).
    pub coriolis_transpose_product: DVector<T>,

    // ABA scratch.
    pub(crate) art_inertia: Vec<Sym6<T>>,
    pub(crate) art_bias: Vec<Vec6<T>>,
    pub(crate) u_force: Vec<Vec6<T>>,
    pub(crate) d_inv: Vec<T>,
    pub(crate) u_tau: Vec<T>,
    pub(crate) bias_acc: Vec<Motion<T>>,
    // Sine and cosine of each joint angle (revolute joints), for the placements.
    pub(crate) sin_cos: Vec<(T, T)>,
    /// One state's body poses on padded columns ([`crate::padded`]; unused by lanes).
    pub(crate) padded_pose: Vec<crate::padded::PaddedPose>,
    // Composite inertias for CRBA.
    pub(crate) composite: Vec<Inertia<T>>,
    // Reflected mass: a Cholesky factor of M, Jᵀu and M⁻¹ Jᵀu.
    pub(crate) chol: DMatrix<f64>,
    pub(crate) rhs: DVector<f64>,
    pub(crate) sol: DVector<f64>,
    // Several reflected masses side by side: Jᵀu and M⁻¹ Jᵀu, lane-interleaved.
    pub(crate) lanes_w: Vec<f64>,
    pub(crate) lanes_y: Vec<f64>,
}

impl<T: Lane> Data<T> {
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        let z = T::zero();
        Data {
            body_pose: vec![Pose::identity(); n],
            frame_pose: vec![Pose::identity(); model.frames().len()],
            joint_motion: vec![Motion::zero(); n],
            world_inertia: vec![Inertia::zero(); n],
            velocity: vec![Motion::zero(); n],
            acceleration: vec![Motion::zero(); n],
            force: vec![Wrench::zero(); n],
            tau: DVector::zeros(n),
            gravity: DVector::zeros(n),
            velocity_product: DVector::zeros(n),
            ddq: DVector::zeros(n),
            mass_matrix: DMatrix::zeros(n, n),
            coriolis_matrix: DMatrix::zeros(n, n),
            coriolis_transpose_product: DVector::zeros(n),
            art_inertia: vec![Sym6::zero(); n],
            art_bias: vec![[z; 6]; n],
            u_force: vec![[z; 6]; n],
            d_inv: vec![z; n],
            u_tau: vec![z; n],
            bias_acc: vec![Motion::zero(); n],
            sin_cos: vec![(z, z); n],
            padded_pose: vec![[crate::F64x4::default(); 4]; n],
            composite: vec![Inertia::zero(); n],
            chol: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
            sol: DVector::zeros(n),
            lanes_w: vec![0.0; n * crate::reflected::LANES],
            lanes_y: vec![0.0; n * crate::reflected::LANES],
        }
    }
}
