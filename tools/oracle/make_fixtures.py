#!/usr/bin/env python3
"""Write Pinocchio fixtures for crates/dynamics/tests/pinocchio_fixtures.rs.

    python3 tools/oracle/make_fixtures.py          # from the repo root

One JSON file per model in crates/dynamics/tests/fixtures/, each with ~20 random
states (fixed seed) and Pinocchio's answers for them. Vectors and matrices are in
Pinocchio's joint order, listed in `joint_names`: the Rust test maps by name
(Pinocchio orders children by joint name, safetrack in file order).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pinocchio_oracle import GRAVITY, REPO, Oracle  # noqa: E402

# name, URDF path relative to the repo root, bodies removed, frame of the Jacobian,
# other descriptions that must give the same answers.
MODELS = [
    ("sawyer_no_head", "../shared/models/sawyer/sawyer.urdf", ["head"], "right_hand",
     ["builtin:sawyer"]),
    ("two_arm", "crates/dynamics/tests/models/two_arm.urdf", [], "r_tool_tip", []),
    ("prismatic_axes", "crates/dynamics/tests/models/prismatic_axes.urdf", [], "slider_f", []),
    ("fixed_masses", "crates/dynamics/tests/models/fixed_masses.urdf", [], "tcp", []),
]

STATES = 20
SEED = 20240611


def as_list(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, dict):
        return {k: as_list(v) for k, v in x.items()}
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


def fixture(name, urdf, remove, jac_frame, same_as, states, seed):
    oracle = Oracle(REPO / urdf, remove)
    rng = np.random.default_rng(seed)
    records = []
    for _ in range(states):
        state = oracle.random_state(rng)
        out = oracle.evaluate(state["q"], state["v"], state["a"], state["tau"], jac_frame)
        records.append(as_list({**state, **out}))
    return {
        "generator": "tools/oracle/make_fixtures.py",
        "pinocchio_version": pin.__version__,
        "model": name,
        "urdf": urdf,
        "remove_bodies": remove,
        "same_as": same_as,
        "gravity": list(GRAVITY),
        "joint_names": oracle.joint_names,
        "frame_names": oracle.link_names,
        "jacobian_frame": jac_frame,
        "seed": seed,
        "states": records,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--out", type=Path, default=REPO / "crates/dynamics/tests/fixtures")
    parser.add_argument("--states", type=int, default=STATES)
    parser.add_argument("--seed", type=int, default=SEED)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for k, (name, urdf, remove, jac_frame, same_as) in enumerate(MODELS):
        data = fixture(name, urdf, remove, jac_frame, same_as, args.states, args.seed + k)
        path = args.out / f"{name}.json"
        path.write_text(dump(data))
        print(f"{path.relative_to(REPO) if path.is_relative_to(REPO) else path}: "
              f"{len(data['joint_names'])} joints, {len(data['frame_names'])} frames, "
              f"{len(data['states'])} states")


if __name__ == "__main__":
    main()
