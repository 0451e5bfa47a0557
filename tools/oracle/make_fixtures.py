#!/usr/bin/env python3
"""Write Pinocchio fixtures for the dynamics tests.

    python3 tools/oracle/make_fixtures.py [--reference SAWYER_URDF] [--check]

From the repo root. The reference Sawyer is --reference, else $SAFETRACK_REFERENCE_SAWYER;
without it only the fixtures of the in-repo models are written (the reference's are kept).
--check writes nothing: it regenerates every fixture and compares it with the committed one.

- crates/dynamics/tests/fixtures/NAME.json (read by pinocchio_fixtures.rs): one model each,
  ~20 random states (fixed seed) and Pinocchio's answers for them, in Pinocchio's joint order
  as listed in `joint_names` (Pinocchio orders children by joint name, safetrack in file
  order: the Rust test maps by name).
- crates/dynamics/tests/fixtures/reference/sawyer_structure.json (read by builtin_sawyer.rs):
  the reference Sawyer's joints, links, frames and bodies as Pinocchio sees them, with and
  without the head.

The reference file itself is never copied: the repository holds only these computed values
(and its SHA-256, to tell a changed reference from a changed generator).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pinocchio_oracle import GRAVITY, REPO, Oracle, edited_urdf  # noqa: E402

FIXTURES = REPO / "crates/dynamics/tests/fixtures"
REFERENCE = None  # stands for the reference Sawyer in MODELS (its path is not in the repo)
REFERENCE_ENV = "SAFETRACK_REFERENCE_SAWYER"

# name, URDF path relative to the repo root (or REFERENCE), bodies removed, frame of the
# Jacobian, other descriptions that must give the same answers.
MODELS = [
    ("sawyer_no_head", REFERENCE, ["head"], "right_hand", ["builtin:sawyer"]),
    ("two_arm", "crates/dynamics/tests/models/two_arm.urdf", [], "r_tool_tip", []),
    ("prismatic_axes", "crates/dynamics/tests/models/prismatic_axes.urdf", [], "slider_f", []),
    ("fixed_masses", "crates/dynamics/tests/models/fixed_masses.urdf", [], "tcp", []),
]
STRUCTURE = "reference/sawyer_structure.json"
STRUCTURE_VARIANTS = [("full", []), ("no_head", ["head"])]

STATES = 20
SEED = 20240611
SOURCE = "the reference Sawyer URDF (Rethink Robotics' published description), not in the repository"


def as_list(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, dict):
        return {k: as_list(v) for k, v in x.items()}
    if isinstance(x, list):
        return [as_list(v) for v in x]
    return x


def dump(data: dict) -> str:
    """JSON with one key per line and one state per line (floats round-trip exactly)."""
    lines = []
    for key, value in data.items():
        if key == "states":
            body = ",\n".join("  " + json.dumps(s, separators=(",", ":")) for s in value)
            lines.append(f' "states": [\n{body}\n ]')
        else:
            lines.append(f" {json.dumps(key)}: {json.dumps(value)}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def fixture(name, urdf, path, remove, jac_frame, same_as, states, seed):
    oracle = Oracle(path, remove)
    rng = np.random.default_rng(seed)
    records = []
    for _ in range(states):
        state = oracle.random_state(rng)
        out = oracle.evaluate(state["q"], state["v"], state["a"], state["tau"], jac_frame)
        records.append(as_list({**state, **out}))
    head = {"generator": "tools/oracle/make_fixtures.py", "pinocchio_version": pin.__version__,
            "model": name}
    if urdf is REFERENCE:
        source = {"urdf": None, "source": SOURCE, "source_sha256": sha256(path)}
    else:
        source = {"urdf": urdf}
    return {
        **head,
        **source,
        "remove_bodies": remove,
        "same_as": same_as,
        "gravity": list(GRAVITY),
        "joint_names": oracle.joint_names,
        "frame_names": oracle.link_names,
        "jacobian_frame": jac_frame,
        "seed": seed,
        "states": records,
    }


def pose(se3: pin.SE3) -> dict:
    return {"rotation": se3.rotation.copy(), "translation": se3.translation.copy()}


def inertia(mass: float, com, i_com) -> dict:
    """Mass, centre of mass and rotational inertia about it, all in one frame."""
    return {"mass": float(mass), "com": np.asarray(com, float), "inertia": np.asarray(i_com, float)}


def numbers(text: str | None, default: str) -> np.ndarray:
    return np.array([float(x) for x in (text or default).split()])


def link_inertial(link: ET.Element) -> dict | None:
    """The link's inertial in the link frame: the URDF's inertial frame turned to link axes."""
    el = link.find("inertial")
    if el is None:
        return None
    origin = el.find("origin")
    xyz = numbers(origin.get("xyz") if origin is not None else None, "0 0 0")
    rpy = numbers(origin.get("rpy") if origin is not None else None, "0 0 0")
    i = el.find("inertia")
    ixx, ixy, ixz, iyy, iyz, izz = (float(i.get(k, "0"))
                                    for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    r = pin.rpy.rpyToMatrix(*rpy)
    return inertia(float(el.find("mass").get("value")), xyz, r @ tensor @ r.T)


def joint_axis(model: pin.Model, data: pin.Data, jid: int) -> np.ndarray:
    """Unit axis in the joint frame, read from the motion subspace (linear; angular)."""
    s = np.asarray(data.joints[jid].S).reshape(6)
    kind = model.joints[jid].shortname()
    return s[:3] if kind.startswith("JointModelP") else s[3:]


def structure(path: Path, remove: list[str]) -> dict:
    """Joints and links in file order, link frames and bodies, as Pinocchio builds them."""
    oracle = Oracle(path, remove)
    m = oracle.model
    d = m.createData()
    pin.forwardKinematics(m, d, pin.neutral(m))
    original = {j.get("name"): j.get("type") for j in ET.parse(path).getroot().findall("joint")}
    text, kept = edited_urdf(Path(path), remove)
    root = ET.fromstring(text)
    body_frame = {name: m.frames[fid] for name, fid in oracle.frame_ids.items()}

    def joint_name(jid: int) -> str | None:
        return m.names[jid] if jid > 0 else None

    joints = []
    for el in root.findall("joint"):
        name, kind = el.get("name"), original[el.get("name")]
        parent, child = el.find("parent").get("link"), el.find("child").get("link")
        parent_frame = body_frame[parent]
        entry = {"name": name, "type": kind, "parent": parent, "child": child}
        if kind == "fixed":
            frame = m.frames[m.getFrameId(name, pin.FIXED_JOINT)]
            assert frame.parentJoint == parent_frame.parentJoint, name
            entry["origin"] = pose(parent_frame.placement.inverse() * frame.placement)
        else:
            jid = m.getJointId(name)
            assert m.parents[jid] == parent_frame.parentJoint, name
            entry["origin"] = pose(parent_frame.placement.inverse() * m.jointPlacements[jid])
            iq, iv = m.joints[jid].idx_q, m.joints[jid].idx_v
            entry.update({
                "axis": joint_axis(m, d, jid),
                "lower": float(m.lowerPositionLimit[iq]),
                "upper": float(m.upperPositionLimit[iq]),
                "velocity": float(m.velocityLimit[iv]),
                "effort": float(m.effortLimit[iv]),
                "damping": float(m.damping[iv]),
                "friction": float(m.friction[iv]),
            })
        joints.append(entry)

    links = []
    for el in root.findall("link"):
        links.append({"name": el.get("name"), "inertial": link_inertial(el)})
    # The generator against Pinocchio's own parse: links behind a fixed joint keep their
    # inertia on that joint's frame.
    for j in joints:
        if j["type"] == "fixed":
            mine = next(link["inertial"] for link in links if link["name"] == j["child"])
            theirs = m.frames[m.getFrameId(j["name"], pin.FIXED_JOINT)].inertia
            if mine is not None:
                assert abs(mine["mass"] - theirs.mass) <= 1e-12 * max(1.0, mine["mass"]), j
                assert np.allclose(mine["com"], theirs.lever, rtol=0, atol=1e-12), j
                assert np.allclose(mine["inertia"], theirs.inertia, rtol=0, atol=1e-12), j

    frames = [{"name": name, "joint": joint_name(body_frame[name].parentJoint),
               "placement": pose(body_frame[name].placement)} for name in kept]
    bodies = []
    for jid in range(1, m.njoints):
        i = m.inertias[jid]
        bodies.append({"joint": m.names[jid], "parent": joint_name(m.parents[jid]),
                       "placement": pose(m.jointPlacements[jid]),
                       "inertia": inertia(i.mass, i.lever, i.inertia)})
    return {"remove_bodies": remove, "joint_names": oracle.joint_names, "joints": joints,
            "links": links, "frames": frames, "bodies": bodies}


def structure_fixture(path: Path) -> dict:
    return as_list({
        "generator": "tools/oracle/make_fixtures.py",
        "pinocchio_version": pin.__version__,
        "model": "sawyer_reference",
        "source": SOURCE,
        "source_sha256": sha256(path),
        "variants": {name: structure(path, remove) for name, remove in STRUCTURE_VARIANTS},
    })


def dump_structure(data: dict) -> str:
    """One key per line, one joint, link, frame or body per line."""
    out = ["{"]
    for key, value in data.items():
        if key != "variants":
            out.append(f" {json.dumps(key)}: {json.dumps(value)},")
    out.append(' "variants": {')
    for k, (name, variant) in enumerate(data["variants"].items()):
        out.append(f"  {json.dumps(name)}: {{")
        items = list(variant.items())
        for n, (key, value) in enumerate(items):
            comma = "," if n + 1 < len(items) else ""
            if isinstance(value, list) and value and isinstance(value[0], dict):
                rows = ",\n".join("    " + json.dumps(v, separators=(",", ":")) for v in value)
                out.append(f"   {json.dumps(key)}: [\n{rows}\n   ]{comma}")
            else:
                out.append(f"   {json.dumps(key)}: {json.dumps(value)}{comma}")
        out.append("  }" + ("," if k + 1 < len(data["variants"]) else ""))
    out.append(" }")
    out.append("}")
    return "\n".join(out) + "\n"


def differences(a, b, where="", tol=1e-12, limit=5) -> list[str]:
    """Where two parsed fixtures differ: names exactly, numbers beyond tol (relative above 1)."""
    found: list[str] = []

    def walk(x, y, at):
        if len(found) >= limit:
            return
        if isinstance(x, dict) and isinstance(y, dict):
            if set(x) != set(y):
                found.append(f"{at}: keys {sorted(set(x) ^ set(y))}")
                return
            for k in x:
                if k != "pinocchio_version":
                    walk(x[k], y[k], f"{at}.{k}")
        elif isinstance(x, list) and isinstance(y, list):
            if len(x) != len(y):
                found.append(f"{at}: {len(x)} vs {len(y)} entries")
                return
            for n, (u, v) in enumerate(zip(x, y)):
                walk(u, v, f"{at}[{n}]")
        elif isinstance(x, (int, float)) and isinstance(y, (int, float)) \
                and not isinstance(x, bool) and not isinstance(y, bool):
            if not abs(x - y) <= tol * max(1.0, abs(x), abs(y)):
                found.append(f"{at}: {x!r} vs {y!r}")
        elif x != y:
            found.append(f"{at}: {x!r} vs {y!r}")

    walk(a, b, where)
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reference", type=Path, default=os.environ.get(REFERENCE_ENV),
                        help=f"the reference Sawyer URDF (default: ${REFERENCE_ENV})")
    parser.add_argument("--out", type=Path, default=FIXTURES)
    parser.add_argument("--check", action="store_true",
                        help="compare with the committed fixtures instead of writing")
    parser.add_argument("--states", type=int, default=STATES)
    parser.add_argument("--seed", type=int, default=SEED)
    args = parser.parse_args()
    if args.reference is not None and not args.reference.is_file():
        raise SystemExit(f"make_fixtures.py: no reference URDF at {args.reference}")

    outputs: list[tuple[Path, str, str]] = []  # path, text, one-line summary
    skipped = []
    for k, (name, urdf, remove, jac_frame, same_as) in enumerate(MODELS):
        path = args.reference if urdf is REFERENCE else REPO / urdf
        if path is None:
            skipped.append(f"{name}.json")
            continue
        data = fixture(name, urdf, path, remove, jac_frame, same_as, args.states,
                       args.seed + k)
        outputs.append((args.out / f"{name}.json", dump(data),
                        f"{len(data['joint_names'])} joints, {len(data['frame_names'])} frames, "
                        f"{len(data['states'])} states"))
    if args.reference is None:
        skipped.append(STRUCTURE)
    else:
        data = structure_fixture(args.reference)
        outputs.append((args.out / STRUCTURE, dump_structure(data),
                        ", ".join(f"{n}: {len(v['joints'])} joints, {len(v['links'])} links"
                                  for n, v in data["variants"].items())))

    def shown(path: Path) -> str:
        return str(path.relative_to(REPO) if path.is_relative_to(REPO) else path)

    failures = 0
    for path, text, summary in outputs:
        if not args.check:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            print(f"{shown(path)}: {summary}")
            continue
        if not path.exists():
            print(f"{shown(path)}: MISSING")
            failures += 1
            continue
        committed = path.read_text()
        if committed == text:
            print(f"{shown(path)}: identical")
            continue
        old, new = json.loads(committed), json.loads(text)
        found = differences(old, new)
        versions = f"Pinocchio {old.get('pinocchio_version')} then, {new.get('pinocchio_version')} now"
        if found:
            failures += 1
            print(f"{shown(path)}: DIFFERS ({versions})")
            if old.get("source_sha256") not in (None, new.get("source_sha256")):
                print("  the reference URDF is not the one the fixture was made from")
            for line in found:
                print(f"  {line}")
        else:
            print(f"{shown(path)}: agrees to 1e-12 ({versions})")
    if skipped:
        print(f"make_fixtures.py: no reference Sawyer given (--reference or ${REFERENCE_ENV}): "
              f"kept {', '.join(skipped)}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
