//! The robot's reflected mass: the mass the arm presents at a point of a link when that
//! point is pushed along a direction (Khatib's operational-space inertia, projected).
//!
//! For a unit direction u (world) and the point's translational Jacobian J (3×n, world),
//! `m_R(q) = (uᵀ J M(q)⁻¹ Jᵀ u)⁻¹` (kg). It is what an impact at that point along u "sees"
//! of the whole arm: ISO/TS 15066's power and force limiting takes it as the robot's
//! effective mass in the two-body model of a collision (the reduced mass
//! `μ = (1/m_R + 1/m_H)⁻¹` with the body region's effective mass m_H).
//!
//! Computed allocation-free: M by CRBA, `w = Jᵀ u` along the point's chain, `M y = w` by
//! a Cholesky factorisation in a workspace of [`Data`], then `m_R = 1 / (wᵀ y)`.

use nalgebra::Vector3;

use crate::crba::composite_mass_matrix;
use crate::data::Data;
use crate::kinematics::{body_placements, world_inertias};
use crate::model::{FrameId, Model, NO_PARENT};

/// The reflected mass (kg) at `point` (in frame `frame`'s coordinates, m) along
/// `direction` (world; any length, normalised here) at configuration `q`.
///
/// `f64::INFINITY` when no joint can move the point along `direction` (a frame on the
/// base, or a direction the joints cannot reach: the arm presents no finite mass there);
/// `NaN` for a zero or non-finite direction. Leaves M(q) and the body placements in `data`.
pub fn reflected_mass(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    point: &Vector3<f64>,
    direction: &Vector3<f64>,
) -> f64 {
    if !factor_mass_matrix(model, data, q) {
        return f64::NAN;
    }
    let f = &model.frames()[frame];
    let Some(body) = f.body else {
        let norm = direction.norm();
        return if norm.is_finite() && norm > 0.0 {
            f64::INFINITY
        } else {
            f64::NAN
        };
    };
    let x = data.body_pose[body].transform_point(&f.placement.transform_point(point));
    reflected_mass_factored(model, data, body, &x, direction)
}

/// M(q) by CRBA and its Cholesky factor, kept in `data` for
/// [`reflected_mass_factored`] (several points and directions at one q for the price of
/// one factorisation). Leaves the body placements at q. `false` if M is not positive
/// definite (a model with a massless chain end, or a non-finite q).
pub fn factor_mass_matrix(model: &Model, data: &mut Data, q: &[f64]) -> bool {
    body_placements(model, data, q);
    factor_mass_matrix_from_placements(model, data)
}

/// [`factor_mass_matrix`] at the body placements already in `data` (after
/// [`crate::frame_pose_at`] or any algorithm that places the bodies at q): a caller that
/// has just placed the bodies does not pay for the kinematics twice. The same result to
/// the last bit.
pub fn factor_mass_matrix_from_placements(model: &Model, data: &mut Data) -> bool {
    world_inertias(model, data);
    composite_mass_matrix(model, data);
    factor_placed_mass_matrix(data)
}

/// The Cholesky factor of the mass matrix already in `data` (by
/// [`crate::mass_matrix_placed`] or [`crate::mass_matrix`] at the q the bodies are placed
/// at), for [`reflected_mass_factored`]: a tick that needs M anyway does not build it
/// twice. `false` if M is not positive definite.
pub fn factor_placed_mass_matrix(data: &mut Data) -> bool {
    data.chol.copy_from(&data.mass_matrix);
    cholesky_in_place(&mut data.chol)
}

/// The reflected mass (kg) at the world point `x` (m) of body `body` along `direction`
/// (world; normalised here), with M factored by [`factor_mass_matrix`] at the q the body
/// placements are at. `INFINITY` and `NaN` as for [`reflected_mass`].
pub fn reflected_mass_factored(
    model: &Model,
    data: &mut Data,
    body: usize,
    x: &Vector3<f64>,
    direction: &Vector3<f64>,
) -> f64 {
    let mut out = [0.0];
    solve_side_by_side::<1>(model, data, &[(body, *x, *direction)], &mut out);
    out[0]
}

/// How many reflected masses [`reflected_masses_factored`] solves side by side.
pub(crate) const LANES: usize = 4;

/// [`reflected_mass_factored`] for each (body, world point (m), direction) of `points`,
/// into `out` (as many): the same figures to the last bit. The triangular solves are
/// latency-bound (each row waits on a division), so up to four are run side by side,
/// each with its own arithmetic in its own order, and their waits overlap.
pub fn reflected_masses_factored(
    model: &Model,
    data: &mut Data,
    points: &[(usize, Vector3<f64>, Vector3<f64>)],
    out: &mut [f64],
) {
    assert_eq!(
        points.len(),
        out.len(),
        "{} points, room for {} masses",
        points.len(),
        out.len()
    );
    for (points, out) in points.chunks(LANES).zip(out.chunks_mut(LANES)) {
        solve_side_by_side::<LANES>(model, data, points, out);
    }
}

/// The reflected masses of up to `L` (body, world point, direction) into `out`, the
/// solves in `L` lanes (one lane: the plain scalar solve).
fn solve_side_by_side<const L: usize>(
    model: &Model,
    data: &mut Data,
    points: &[(usize, Vector3<f64>, Vector3<f64>)],
    out: &mut [f64],
) {
    let n = model.dof();
    // Lane-interleaved: entry i of lane l is at i L + l. A lane with no point, or with
    // a direction that is not one, stays zero.
    let (l, w, y) = (
        data.chol.as_slice(),
        &mut data.lanes_w[..n * L],
        &mut data.lanes_y[..n * L],
    );
    w.fill(0.0);
    let mut valid = [false; L];
    for (lane, &(body, x, direction)) in points.iter().enumerate() {
        let norm = direction.norm();
        if !(norm.is_finite() && norm > 0.0) {
            continue;
        }
        valid[lane] = true;
        // w = Jᵀ u along the point's chain.
        let u = direction / norm;
        let mut j = body;
        while j != NO_PARENT {
            w[j * L + lane] = data.joint_motion[j].point_velocity(&x).dot(&u);
            j = model.parents[j];
        }
    }
    // y = M⁻¹ w: L z = w, then Lᵀ y = z. Column i of `chol` holds row i of L above
    // the diagonal (Lᵀ) and column i of L below it, so both passes read contiguous
    // slices.
    for i in 0..n {
        let col = &l[i * n..(i + 1) * n];
        let mut s = [0.0; L];
        s.copy_from_slice(&w[i * L..(i + 1) * L]);
        for (k, lik) in col[..i].iter().enumerate() {
            let yk = &y[k * L..(k + 1) * L];
            for (s, yk) in s.iter_mut().zip(yk) {
                *s -= lik * yk;
            }
        }
        for (yi, s) in y[i * L..(i + 1) * L].iter_mut().zip(&s) {
            *yi = s / col[i];
        }
    }
    for i in (0..n).rev() {
        let col = &l[i * n..(i + 1) * n];
        let mut s = [0.0; L];
        s.copy_from_slice(&y[i * L..(i + 1) * L]);
        for (k, lki) in (i + 1..n).zip(&col[i + 1..]) {
            let yk = &y[k * L..(k + 1) * L];
            for (s, yk) in s.iter_mut().zip(yk) {
                *s -= lki * yk;
            }
        }
        for (yi, s) in y[i * L..(i + 1) * L].iter_mut().zip(&s) {
            *yi = s / col[i];
        }
    }
    // wᵀ y, summed as nalgebra's dot sums it: through `rhs` and `sol`.
    for (lane, o) in out.iter_mut().enumerate() {
        if !valid[lane] {
            *o = f64::NAN;
            continue;
        }
        for i in 0..n {
            data.rhs[i] = data.lanes_w[i * L + lane];
            data.sol[i] = data.lanes_y[i * L + lane];
        }
        let inverse = data.rhs.dot(&data.sol);
        *o = if inverse > 0.0 {
            1.0 / inverse
        } else if inverse.is_nan() {
            f64::NAN
        } else {
            f64::INFINITY
        };
    }
}

/// Cholesky factorisation `A = L Lᵀ` of a symmetric positive-definite matrix, L written
/// into the lower triangle and Lᵀ into the upper one (so that a row of L is a contiguous
/// column). `false` if A is not positive definite (a non-positive pivot).
fn cholesky_in_place(a: &mut nalgebra::DMatrix<f64>) -> bool {
    let n = a.nrows();
    let a = a.as_mut_slice();
    // Column-major: entry (i, k) is a[i + k n]; row i of L left of column j is the
    // upper part a[i n .. i n + j] of column i, written as each column of L is found.
    for j in 0..n {
        let mut d = a[j + j * n];
        for ljk in &a[j * n..j * n + j] {
            d -= ljk * ljk;
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[j + j * n] = d;
        for i in j + 1..n {
            let mut s = a[i + j * n];
            for (lik, ljk) in a[i * n..i * n + j].iter().zip(&a[j * n..j * n + j]) {
                s -= lik * ljk;
            }
            let lij = s / d;
            a[i + j * n] = lij;
            a[j + i * n] = lij;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{frame_jacobian, Model};
    use nalgebra::{DMatrix, Matrix6xX};

    fn sawyer() -> Model {
        let mut m =
            Model::from_urdf_str(crate::builtin_urdf("sawyer").unwrap(), "sawyer", None).unwrap();
        m.remove_body("head").unwrap();
        m
    }

    /// Against the textbook formula with nalgebra's own inverse, at several states and
    /// directions.
    #[test]
    fn equals_the_inverse_of_u_j_minv_jt_u() {
        let model = sawyer();
        let mut data = Data::new(&model);
        let hand = model.frame_id("right_hand").unwrap();
        let point = Vector3::new(0.01, -0.02, 0.05);
        let mut jac = Matrix6xX::zeros(model.dof());
        for (i, u) in [Vector3::x(), Vector3::new(0.3, -1.0, 0.5), Vector3::z()]
            .iter()
            .enumerate()
        {
            let q: Vec<f64> = (0..7).map(|j| 0.3 * ((i * 7 + j) as f64).sin()).collect();
            let m_r = reflected_mass(&model, &mut data, &q, hand, &point, u);
            let m: DMatrix<f64> = crate::mass_matrix(&model, &mut data, &q).clone();
            frame_jacobian(&model, &mut data, &q, hand, &point, &mut jac);
            let jl = jac.rows(0, 3).into_owned();
            let un = u.normalize();
            let lambda_inv =
                (un.transpose() * &jl * m.try_inverse().unwrap() * jl.transpose() * un)[0];
            let expected = 1.0 / lambda_inv;
            assert!(
                (m_r - expected).abs() < 1e-10 * expected,
                "{m_r} against {expected}"
            );
            assert!(m_r > 0.0 && m_r < 100.0, "{m_r} kg at the hand");
        }
    }

    /// Side by side (five points: a full batch of four and one more) each mass is the one
    /// a point gets alone, to the last bit, a direction that is none included.
    #[test]
    fn masses_side_by_side_are_the_masses_one_by_one() {
        let model = sawyer();
        let mut data = Data::new(&model);
        let q: Vec<f64> = (0..7).map(|j| 0.4 * (j as f64 + 0.5).cos()).collect();
        assert!(factor_mass_matrix(&model, &mut data, &q));
        let points: Vec<(usize, Vector3<f64>, Vector3<f64>)> = (0..5)
            .map(|i| {
                let x = Vector3::new(0.3 + 0.1 * i as f64, -0.2, 0.5);
                let u = if i == 2 {
                    Vector3::zeros()
                } else {
                    Vector3::new(0.2 * i as f64 - 0.3, 1.0, 0.4)
                };
                (6 - i, x, u)
            })
            .collect();
        let mut side_by_side = [0.0; 5];
        reflected_masses_factored(&model, &mut data, &points, &mut side_by_side);
        for (&(body, x, u), m) in points.iter().zip(side_by_side) {
            let alone = reflected_mass_factored(&model, &mut data, body, &x, &u);
            assert!(
                alone.to_bits() == m.to_bits(),
                "{alone} alone, {m} side by side"
            );
        }
        assert!(side_by_side[2].is_nan());
    }

    /// A single prismatic joint along x carrying 3 kg: the mass along x is 3 kg, along a
    /// direction at 60° to x it is 3 / cos²(60°) = 12 kg, across it infinite.
    #[test]
    fn a_slider_presents_its_mass_along_its_axis_only() {
        let urdf = r#"<robot name="slider"><link name="base"/>
          <link name="cart"><inertial><mass value="3.0"/>
            <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
          <joint name="x" type="prismatic"><parent link="base"/><child link="cart"/>
            <axis xyz="1 0 0"/><limit effort="10" lower="-1" upper="1" velocity="1"/></joint>
        </robot>"#;
        let model = Model::from_urdf_str(urdf, "slider", None).unwrap();
        let mut data = Data::new(&model);
        let cart = model.frame_id("cart").unwrap();
        let p = Vector3::zeros();
        let along = reflected_mass(&model, &mut data, &[0.2], cart, &p, &Vector3::x());
        assert!((along - 3.0).abs() < 1e-12, "{along}");
        let slanted = Vector3::new(0.5, 3f64.sqrt() / 2.0, 0.0);
        let at_60 = reflected_mass(&model, &mut data, &[0.2], cart, &p, &slanted);
        assert!((at_60 - 12.0).abs() < 1e-9, "{at_60}");
        let across = reflected_mass(&model, &mut data, &[0.2], cart, &p, &Vector3::y());
        assert!(across.is_infinite());
        assert!(reflected_mass(&model, &mut data, &[0.2], cart, &p, &Vector3::zeros()).is_nan());
    }
}
