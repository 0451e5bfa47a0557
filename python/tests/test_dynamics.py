"""Every dynamics function of safetrack.Model against Pinocchio (an independent
implementation), on builtin:sawyer without its head and on a generated branching tree;
the batched forms against the single-state ones and Pinocchio."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_oracle import GRAVITY, Oracle, permutation

import safetrack as st

STATES = 25
TOL = 1e-9  # relative to each quantity's magnitude (absolute below 1)


def close(ours, theirs, what: str):
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert ours.shape == theirs.shape, (what, ours.shape, theirs.shape)
    scale = max(1.0, float(np.abs(theirs).max(initial=0.0)))
    err = float(np.abs(ours - theirs).max(initial=0.0)) / scale
    assert err <= TOL, f"{what}: relative error {err:.3e}"


class Pair:
    """A safetrack model and the Pinocchio oracle of the same robot, with the joint
    permutation between them (Pinocchio orders joints its own way)."""

    def __init__(self, model: st.Model, urdf: Path, remove: list[str], jac_frame: str):
        self.model = model
        self.model.gravity = GRAVITY
        self.oracle = Oracle(urdf, remove, GRAVITY)
        names = model.joint_names
        assert sorted(names) == sorted(self.oracle.joint_names)
        self.perm = permutation(names, self.oracle.joint_names)  # x_pin = x_ours[perm]
        self.inv = np.argsort(self.perm)  # x_ours = x_pin[inv]
        self.jac_frame = jac_frame
        self.rng = np.random.default_rng(3)

    def state(self):
        s = self.oracle.random_state(self.rng)
        return {k: s[k][self.inv] for k in ("q", "v", "a", "tau")}

    def expected(self, s):
        return self.oracle.evaluate(*(s[k][self.perm] for k in ("q", "v", "a", "tau")),
                                    jacobian_frame=self.jac_frame)

    def vec(self, x):  # Pinocchio order -> ours
        return np.asarray(x)[self.inv]

    def mat(self, x):
        return np.asarray(x)[np.ix_(self.inv, self.inv)]


@pytest.fixture(params=["sawyer", "tree"], scope="module")
def pair(request, sawyer_urdf, tree_urdf) -> Pair:
    if request.param == "sawyer":
        m = st.Model.load("builtin:sawyer")
        m.remove_body("head")
        return Pair(m, sawyer_urdf, ["head"], "right_hand")
    m = st.Model.load(tree_urdf)
    return Pair(m, tree_urdf, [], "link10")


def test_structure(pair: Pair):
    m = pair.model
    assert m.dof == pair.oracle.dof
    assert set(pair.oracle.link_names) <= set(m.frame_names)
    np.testing.assert_array_equal(m.gravity, GRAVITY)


def test_tree_branches(tree_urdf):
    # The generated tree does branch: some link is the parent of two joints.
    import xml.etree.ElementTree as ET

    parents = [j.find("parent").get("link") for j in ET.parse(tree_urdf).getroot().iter("joint")]
    assert max(parents.count(p) for p in set(parents)) >= 2


def test_every_function_matches_pinocchio(pair: Pair):
    m = pair.model
    for _ in range(STATES):
        s = pair.state()
        pin_out = pair.expected(s)
        q, v, a, tau = s["q"], s["v"], s["a"], s["tau"]
        close(m.inverse_dynamics(q, v, a), pair.vec(pin_out["inverse_dynamics"]), "rnea")
        close(m.mass_matrix(q), pair.mat(pin_out["mass_matrix"]), "crba")
        close(m.gravity_torque(q), pair.vec(pin_out["gravity_torque"]), "gravity")
        close(m.velocity_product(q, v), pair.vec(pin_out["velocity_product"]), "C v")
        close(m.coriolis_matrix(q, v), pair.mat(pin_out["coriolis_matrix"]), "C")
        close(m.forward_dynamics(q, v, tau), pair.vec(pin_out["forward_dynamics"]), "aba")
        for link, pose in pin_out["frames"].items():
            t = m.frame_transform(q, link)
            close(t[:3, :3], pose["rotation"], f"R {link}")
            close(t[:3, 3], pose["translation"], f"p {link}")
            np.testing.assert_array_equal(t[3], [0, 0, 0, 1])
        jac = np.asarray(pin_out["jacobian"])[:, pair.inv]
        close(m.frame_jacobian(q, pair.jac_frame), jac, "J")


def test_jacobian_at_a_point(pair: Pair):
    m = pair.model
    point = np.array([0.05, -0.02, 0.1])  # frame coordinates (m)
    for _ in range(5):
        s = pair.state()
        pin_out = pair.expected(s)
        jac = np.asarray(pin_out["jacobian"])[:, pair.inv]
        r = pin_out["frames"][pair.jac_frame]["rotation"] @ point
        # v_point = v_origin + ω × r.
        expected = jac.copy()
        expected[:3] -= pin.skew(r) @ jac[3:]
        close(m.frame_jacobian(s["q"], pair.jac_frame, point=point), expected, "J at a point")


def test_reflected_mass_matches_pinocchio(pair: Pair):
    """m_R = (uᵀ J M⁻¹ Jᵀ u)⁻¹ against Pinocchio's frame Jacobian and M⁻¹
    (`Oracle.reflected_mass`), single and batched."""
    m = pair.model
    point = np.array([0.02, 0.03, -0.04])  # frame coordinates (m)
    qs, expected = [], []
    for k in range(5):
        s = pair.state()
        u = pair.rng.normal(size=3)
        theirs = pair.oracle.reflected_mass(s["q"][pair.perm], pair.jac_frame, point, u)
        ours = m.reflected_mass(s["q"], pair.jac_frame, u, point=point)
        assert isinstance(ours, float)
        assert abs(ours - theirs) <= 1e-10 * theirs, (ours, theirs)
        qs.append(s["q"])
        expected.append(m.reflected_mass(s["q"], pair.jac_frame, [0.0, 0.0, 1.0], point=point))
    batch = m.reflected_mass_batch(np.array(qs), pair.jac_frame, [0.0, 0.0, 1.0], point=point)
    assert batch.shape == (5,)
    np.testing.assert_array_equal(batch, expected)
    with pytest.raises(ValueError, match="direction"):
        m.reflected_mass(qs[0], pair.jac_frame, [0.0, 0.0, 0.0])


def pinocchio_fext(pair: Pair, q_pin, wrenches):
    """Our world wrenches about the origin, per moving body (our joint order), as
    Pinocchio's per-joint local forces."""
    om, od = pair.oracle.model, pair.oracle.data
    pin.forwardKinematics(om, od, q_pin)
    out = [pin.Force.Zero() for _ in range(om.njoints)]
    ours = {n: i for i, n in enumerate(pair.model.joint_names)}
    for j in range(1, om.njoints):
        w = wrenches[ours[om.names[j]]]
        out[j] = od.oMi[j].actInv(pin.Force(w[:3], w[3:]))
    return out


def test_external_wrenches_match_pinocchio(pair: Pair):
    m = pair.model
    om, od = pair.oracle.model, pair.oracle.data
    rng = np.random.default_rng(5)
    for _ in range(5):
        s = pair.state()
        fext = rng.uniform(-10, 10, (m.dof, 6))
        qp, vp, ap, tp = (s[k][pair.perm] for k in ("q", "v", "a", "tau"))
        pf = pinocchio_fext(pair, qp, fext)
        expected = pin.rnea(om, od, qp, vp, ap, pf).copy()
        close(m.inverse_dynamics(s["q"], s["v"], s["a"], fext=fext), pair.vec(expected),
              "rnea with fext")
        expected = pin.aba(om, od, qp, vp, tp, pf).copy()
        close(m.forward_dynamics(s["q"], s["v"], s["tau"], fext=fext), pair.vec(expected),
              "aba with fext")


def test_batches_equal_single_calls_and_pinocchio(pair: Pair):
    m = pair.model
    states = [pair.state() for _ in range(12)]
    Q, V, A, T = (np.array([s[k] for s in states]) for k in ("q", "v", "a", "tau"))
    F = np.random.default_rng(9).uniform(-5, 5, (len(states), m.dof, 6))
    frame = pair.jac_frame
    point = np.array([0.0, 0.03, -0.01])
    batches = {
        "inverse_dynamics": (m.inverse_dynamics_batch(Q, V, A),
                             [m.inverse_dynamics(q, v, a) for q, v, a in zip(Q, V, A)]),
        "inverse_dynamics fext": (m.inverse_dynamics_batch(Q, V, A, fext=F),
                                  [m.inverse_dynamics(q, v, a, f) for q, v, a, f in zip(Q, V, A, F)]),
        "mass_matrix": (m.mass_matrix_batch(Q), [m.mass_matrix(q) for q in Q]),
        "gravity_torque": (m.gravity_torque_batch(Q), [m.gravity_torque(q) for q in Q]),
        "velocity_product": (m.velocity_product_batch(Q, V),
                             [m.velocity_product(q, v) for q, v in zip(Q, V)]),
        "coriolis_matrix": (m.coriolis_matrix_batch(Q, V),
                            [m.coriolis_matrix(q, v) for q, v in zip(Q, V)]),
        "forward_dynamics": (m.forward_dynamics_batch(Q, V, T),
                             [m.forward_dynamics(q, v, t) for q, v, t in zip(Q, V, T)]),
        "forward_dynamics fext": (m.forward_dynamics_batch(Q, V, T, F),
                                  [m.forward_dynamics(q, v, t, f) for q, v, t, f in zip(Q, V, T, F)]),
        "frame_transform": (m.frame_transform_batch(Q, frame),
                            [m.frame_transform(q, frame) for q in Q]),
        "frame_jacobian": (m.frame_jacobian_batch(Q, frame, point=point),
                           [m.frame_jacobian(q, frame, point) for q in Q]),
    }
    for name, (batch, singles) in batches.items():
        # The same code per state: the very same bits.
        np.testing.assert_array_equal(batch, np.array(singles), err_msg=name)
    for k, s in enumerate(states):
        pin_out = pair.expected(s)
        close(batches["inverse_dynamics"][0][k], pair.vec(pin_out["inverse_dynamics"]), "rnea")
        close(batches["mass_matrix"][0][k], pair.mat(pin_out["mass_matrix"]), "crba")
        close(batches["forward_dynamics"][0][k], pair.vec(pin_out["forward_dynamics"]), "aba")


def test_invariants(pair: Pair):
    """Checks that need no oracle: M symmetric positive definite, Ṁ − 2C skew, ABA the
    inverse of RNEA."""
    m = pair.model
    s = pair.state()
    q, v = s["q"], s["v"]
    mass = m.mass_matrix(q)
    np.testing.assert_allclose(mass, mass.T, atol=1e-12)
    assert np.linalg.eigvalsh(mass).min() > 0
    tau = m.inverse_dynamics(q, v, s["a"])
    np.testing.assert_allclose(m.forward_dynamics(q, v, tau), s["a"], atol=1e-8)
    h = 1e-6
    mdot = (m.mass_matrix(q + h * v) - m.mass_matrix(q - h * v)) / (2 * h)
    skew = mdot - 2 * m.coriolis_matrix(q, v)
    np.testing.assert_allclose(skew, -skew.T, atol=1e-5 * (1 + np.abs(mdot).max()))
