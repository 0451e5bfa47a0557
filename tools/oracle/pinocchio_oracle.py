"""Pinocchio as an independent oracle for safetrack's dynamics.

Shared by make_fixtures.py (writes the committed test fixtures) and crosscheck.py
(compares the `safetrack dynamics` command with Pinocchio live). Pinocchio is a
tool of the tests only (`pip install pin`), never a dependency of the product.

Conventions match safetrack's: spatial vectors and Jacobian rows are (linear;
angular), the Jacobian is world-aligned at the frame origin, a pose maps frame
coordinates to world coordinates (x_world = R x_frame + p).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

GRAVITY = (0.0, 0.0, -9.80665)

REPO = Path(__file__).resolve().parents[2]


def edited_urdf(urdf_path: Path, remove_bodies: list[str]) -> tuple[str, list[str]]:
    """The URDF text ready for Pinocchio, and the names of the links it keeps.

    - Each body in `remove_bodies` is dropped with its whole subtree (links and the
      joints leading to them), like safetrack's `remove_body` / MATLAB `removeBody`.
    - `continuous` joints become `revolute` ones: Pinocchio models a continuous
      joint with nq = 2 (cos, sin), safetrack with one angle. Dynamics do not read
      position limits, so wide ones are added (urdfdom needs a <limit>).
    """
    root = ET.parse(urdf_path).getroot()
    joints = root.findall("joint")
    children: dict[str, list[str]] = {}
    for j in joints:
        children.setdefault(j.find("parent").get("link"), []).append(j.find("child").get("link"))
    links = [link.get("name") for link in root.findall("link")]
    drop: set[str] = set()
    for body in remove_bodies:
        if body not in links:
            raise SystemExit(f"{urdf_path}: no link named {body!r} to remove")
        stack = [body]
        while stack:
            name = stack.pop()
            drop.add(name)
            stack.extend(children.get(name, []))
    for link in root.findall("link"):
        if link.get("name") in drop:
            root.remove(link)
    for j in joints:
        if j.find("child").get("link") in drop:
            root.remove(j)
            continue
        if j.get("type") == "continuous":
            j.set("type", "revolute")
            limit = j.find("limit")
            if limit is None:
                limit = ET.SubElement(j, "limit")
                limit.set("effort", "0")
                limit.set("velocity", "0")
            limit.set("lower", "-1e6")
            limit.set("upper", "1e6")
    kept = [name for name in links if name not in drop]
    return ET.tostring(root, encoding="unicode"), kept


class Oracle:
    """A Pinocchio model of one URDF (with bodies removed) and its workspace."""

    def __init__(self, urdf_path: Path, remove_bodies: list[str], gravity=GRAVITY):
        text, self.link_names = edited_urdf(Path(urdf_path), list(remove_bodies))
        self.model = pin.buildModelFromXML(text)
        self.model.gravity = pin.Motion(np.array([*gravity, 0.0, 0.0, 0.0]))
        if self.model.nq != self.model.nv:
            raise SystemExit(f"{urdf_path}: nq != nv after editing; unsupported joint kind")
        self.data = self.model.createData()
        self.joint_names = [self.model.names[i] for i in range(1, self.model.njoints)]
        self.frame_ids = {}
        for name in self.link_names:
            fid = self.model.getFrameId(name, pin.BODY)
            if fid >= len(self.model.frames):
                raise SystemExit(f"{urdf_path}: Pinocchio has no body frame {name!r}")
            self.frame_ids[name] = fid
        self.check_inertias()

    @property
    def dof(self) -> int:
        return self.model.nv

    def check_inertias(self):
        """Physically valid inertias for every moving body (skip ~zero-mass ones)."""
        for i in range(1, self.model.njoints):
            inertia = self.model.inertias[i]
            if inertia.mass < 1e-6:
                continue
            ev = np.linalg.eigvalsh(inertia.inertia)
            ok = ev.min() > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-12)
            if not ok:
                raise SystemExit(f"body of joint {self.model.names[i]}: invalid inertia {ev}")

    def random_state(self, rng: np.random.Generator) -> dict[str, np.ndarray]:
        """q within the joint limits (revolute angles within +-pi), v, a, tau."""
        lo = np.maximum(self.model.lowerPositionLimit, -np.pi)
        hi = np.minimum(self.model.upperPositionLimit, np.pi)
        n = self.dof
        return {
            "q": rng.uniform(lo, hi),
            "v": rng.uniform(-2.0, 2.0, n),
            "a": rng.uniform(-3.0, 3.0, n),
            "tau": rng.uniform(-5.0, 5.0, n),
        }

    def evaluate(self, q, v, a, tau, jacobian_frame: str | None = None) -> dict:
        """Every quantity safetrack checks, in Pinocchio's joint order."""
        m, d = self.model, self.data
        q, v, a, tau = (np.asarray(x, dtype=float) for x in (q, v, a, tau))
        out = {}
        out["inverse_dynamics"] = pin.rnea(m, d, q, v, a).copy()
        mass = pin.crba(m, d, q).copy()
        mass = np.triu(mass) + np.triu(mass, 1).T  # Pinocchio fills the upper triangle
        out["mass_matrix"] = mass
        gravity = pin.computeGeneralizedGravity(m, d, q).copy()
        out["gravity_torque"] = gravity
        out["velocity_product"] = pin.nonLinearEffects(m, d, q, v).copy() - gravity
        out["forward_dynamics"] = pin.aba(m, d, q, v, tau).copy()
        out["coriolis_matrix"] = pin.computeCoriolisMatrix(m, d, q, v).copy()
        out["kinetic_energy"] = float(pin.computeKineticEnergy(m, d, q, v))
        out["potential_energy"] = float(pin.computePotentialEnergy(m, d, q))
        pin.forwardKinematics(m, d, q)
        pin.updateFramePlacements(m, d)
        out["frames"] = {
            name: {
                "translation": d.oMf[fid].translation.copy(),
                "rotation": d.oMf[fid].rotation.copy(),
            }
            for name, fid in self.frame_ids.items()
        }
        if jacobian_frame is not None:
            pin.computeJointJacobians(m, d, q)
            pin.updateFramePlacements(m, d)
            fid = self.frame_ids[jacobian_frame]
            jac = pin.getFrameJacobian(m, d, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            out["jacobian"] = jac.copy()
        self.self_check(q, v, out)
        return out

    def reflected_mass(self, q, link: str, point, direction) -> float:
        """(uᵀ J M⁻¹ Jᵀ u)⁻¹ (kg) at `point` (m, the link's frame) along `direction`
        (world), J the point's translational Jacobian, from Pinocchio's frame Jacobian and
        its M⁻¹ (computeMinverse): an implementation independent of safetrack's."""
        m, d = self.model, self.data
        fid = self.frame_ids[link]
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        j = pin.getFrameJacobian(m, d, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        r = d.oMf[fid].rotation @ np.asarray(point, dtype=float)
        # v_point = v_origin + ω × r = v_origin − r × ω.
        skew = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        jl = j[:3] - skew @ j[3:]
        minv = pin.computeMinverse(m, d, q)
        minv = np.triu(minv) + np.triu(minv, 1).T
        u = np.asarray(direction, dtype=float)
        u = u / np.linalg.norm(u)
        w = jl.T @ u
        inv = float(w @ minv @ w)
        return 1.0 / inv if inv > 0 else float("inf")

    def self_check(self, q, v, out):
        """Pinocchio against itself: C v = nle - g, and M' - 2C skew-symmetric."""
        cv = out["coriolis_matrix"] @ v
        scale = 1.0 + np.abs(out["velocity_product"]).max()
        assert np.abs(cv - out["velocity_product"]).max() < 1e-10 * scale
        h = 1e-6
        m_plus = pin.crba(self.model, self.data, q + h * v).copy()
        m_minus = pin.crba(self.model, self.data, q - h * v).copy()
        mdot = (np.triu(m_plus) - np.triu(m_minus)) / (2 * h)
        mdot = np.triu(mdot) + np.triu(mdot, 1).T
        skew = mdot - 2 * out["coriolis_matrix"]
        assert np.abs(skew + skew.T).max() < 1e-5 * (1.0 + np.abs(mdot).max())


def permutation(src: list[str], dst: list[str]) -> np.ndarray:
    """perm such that x_dst = x_src[perm] (both lists of joint names)."""
    index = {n: i for i, n in enumerate(src)}
    return np.array([index[n] for n in dst], dtype=int)


def export_model(model: pin.Model, path: Path):
    """Write `model` as plain text for bench_pinocchio.cpp (one line per joint).

    The C++ bench rebuilds the very same model with addJoint/appendBodyToJoint
    instead of calling Pinocchio's prebuilt URDF parser: a model made by the
    prebuilt libraries (compiled for baseline x86-64) and used by code compiled
    with -march=native do not share Eigen's memory layout and crash.

    Line: name parent kind  axis (3)  R (9, row-major)  p (3)  mass  com (3)
          I (xx xy xz yy yz zz)  lower upper
    kind is Pinocchio's joint short name (JointModelRZ, JointModelRevoluteUnaligned, ...).
    """
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    lines = [f"joints {model.njoints - 1}"]
    for i in range(1, model.njoints):
        joint = model.joints[i]
        kind = joint.shortname()
        if joint.nq != 1 or joint.nv != 1:
            raise SystemExit(f"joint {model.names[i]}: {kind} is not a 1-dof joint")
        s = np.asarray(data.joints[i].S).reshape(6)  # (linear; angular) motion subspace
        axis = s[:3] if "Prismatic" in kind or kind.startswith("JointModelP") else s[3:]
        placement = model.jointPlacements[i]
        inertia = model.inertias[i]
        tensor = inertia.inertia
        numbers = [
            *axis,
            *placement.rotation.reshape(9),
            *placement.translation,
            inertia.mass,
            *inertia.lever,
            tensor[0, 0], tensor[0, 1], tensor[0, 2], tensor[1, 1], tensor[1, 2], tensor[2, 2],
            model.lowerPositionLimit[joint.idx_q],
            model.upperPositionLimit[joint.idx_q],
        ]
        text = " ".join(repr(float(x)) for x in numbers)
        lines.append(f"{model.names[i]} {model.parents[i]} {kind} {text}")
    Path(path).write_text("\n".join(lines) + "\n")
