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

use crate::crba::mass_matrix;
use crate::data::Data;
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
    mass_matrix(model, data, q);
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
    let norm = direction.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return f64::NAN;
    }
    let u = direction / norm;
    let n = model.dof();
    data.rhs.fill(0.0);
    let mut j = body;
    while j != NO_PARENT {
        data.rhs[j] = data.joint_motion[j].point_velocity(x).dot(&u);
        j = model.parents[j];
    }
    // w = Jᵀ u is kept in `rhs`; y = M⁻¹ w goes to `sol`: L z = w, then Lᵀ y = z (L in
    // the lower triangle of `chol`).
    data.sol.copy_from(&data.rhs);
    for i in 0..n {
        let mut s = data.sol[i];
        for k in 0..i {
            s -= data.chol[(i, k)] * data.sol[k];
        }
        data.sol[i] = s / data.chol[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = data.sol[i];
        for k in i + 1..n {
            s -= data.chol[(k, i)] * data.sol[k];
        }
        data.sol[i] = s / data.chol[(i, i)];
    }
    let inverse = data.rhs.dot(&data.sol);
    if inverse > 0.0 {
        1.0 / inverse
    } else if inverse.is_nan() {
        f64::NAN
    } else {
        f64::INFINITY
    }
}

/// Cholesky factorisation `A = L Lᵀ` of a symmetric positive-definite matrix, L written
/// into the lower triangle (the upper one is left as it was). `false` if A is not
/// positive definite (a non-positive pivot).
fn cholesky_in_place(a: &mut nalgebra::DMatrix<f64>) -> bool {
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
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
