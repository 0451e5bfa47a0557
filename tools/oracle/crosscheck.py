#!/usr/bin/env python3
"""Cross-check `safetrack dynamics` against Pinocchio, live.

    python3 tools/oracle/crosscheck.py                    # the in-repo models, 200 states each
    python3 tools/oracle/crosscheck.py --urdf PATH [--remove-body NAME]...

Pipes random states as JSON lines into `safetrack dynamics --urdf ... --remove-body ...`,
evaluates the same states with Pinocchio and compares inverse dynamics, mass matrix,
gravity torque, velocity product, Coriolis matrix, forward dynamics, the pose of every
link frame (joints mapped by name) and the reflected mass at a random point of a random
link along a random direction (against Pinocchio's Jacobian and M⁻¹). Prints the largest relative error of each quantity
and exits non-zero on any disagreement beyond --tol, any error line, or mismatched names.

The binary is --bin, else $SAFETRACK_BIN, else release/safetrack in $CARGO_TARGET_DIR or
target/ (built with `cargo build --release -p safetrack` when missing). The reference
Sawyer is not in the repository: tools/oracle/shared_checks.sh passes it as --urdf.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pinocchio_oracle import GRAVITY, REPO, Oracle, permutation  # noqa: E402

# (what the binary loads, what Pinocchio loads, bodies removed); paths from the repo root.
DEFAULT_MODELS = [
    ("builtin:sawyer", "models/sawyer.urdf", ["head"]),
    ("crates/dynamics/tests/models/two_arm.urdf", None, []),
    ("crates/dynamics/tests/models/prismatic_axes.urdf", None, []),
    ("crates/dynamics/tests/models/fixed_masses.urdf", None, []),
]

QUANTITIES = [
    ("inverse_dynamics", "vector"),
    ("mass_matrix", "matrix"),
    ("gravity_torque", "vector"),
    ("velocity_product", "vector"),
    ("coriolis_matrix", "matrix"),
    ("forward_dynamics", "vector"),
]


def resolve(spec: str) -> str:
    if spec.startswith("builtin:") or os.path.isabs(spec):
        return spec
    return str((REPO / spec).resolve()) if (REPO / spec).exists() else spec


def binary(args) -> list[str]:
    path = args.bin or os.environ.get("SAFETRACK_BIN")
    if path:
        return [path]
    default = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")) / "release/safetrack"
    if not default.exists():
        print(f"crosscheck: building {default}", file=sys.stderr)
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "safetrack"], cwd=REPO,
                       check=True)
    return [str(default)]


def rel_error(ours: np.ndarray, theirs: np.ndarray) -> float:
    scale = max(1.0, float(np.abs(theirs).max(initial=0.0)))
    if ours.shape != theirs.shape:
        return float("inf")
    err = np.abs(ours - theirs)
    if np.isnan(err).any():
        return float("inf")
    return float(err.max(initial=0.0)) / scale


def crosscheck(cmd: list[str], spec: str, pin_urdf: str, remove: list[str], states: int,
               seed: int, tol: float) -> list[str]:
    """Runs one model; returns the list of problems (empty when all agree)."""
    problems: list[str] = []
    oracle = Oracle(Path(resolve(pin_urdf)), remove, GRAVITY)
    base = [*cmd, "dynamics", "--urdf", resolve(spec)]
    for body in remove:
        base += ["--remove-body", body]
    base += ["--gravity", ",".join(repr(g) for g in GRAVITY)]

    info_run = subprocess.run([*base, "--info"], capture_output=True, text=True)
    if info_run.returncode != 0:
        return [f"`{' '.join(base)} --info` failed: {info_run.stderr.strip()}"]
    info = json.loads(info_run.stdout)
    names = info["joint_names"]
    if sorted(names) != sorted(oracle.joint_names):
        return [f"joint names: safetrack {names} vs Pinocchio {oracle.joint_names}"]
    perm = permutation(names, oracle.joint_names)  # x_pin = x_ours[perm]
    inverse = np.argsort(perm)  # x_ours = x_pin[inverse]
    missing = sorted(set(oracle.link_names) - set(info["frames"]))
    if missing:
        problems.append(f"frames missing in safetrack: {missing}")

    rng = np.random.default_rng(seed)
    inputs, expected = [], []
    # The reflected mass at a random point of a random moving link along a random
    # direction, one per state.
    movers = [l for l in oracle.link_names if l in info["frames"] and l in oracle.frame_ids
              and oracle.model.frames[oracle.frame_ids[l]].parentJoint > 0]
    for _ in range(states):
        s = oracle.random_state(rng)
        line = {k: s[k][inverse].tolist() for k in ("q", "v", "a", "tau")}
        pin_out = oracle.evaluate(s["q"], s["v"], s["a"], s["tau"])
        if movers:
            link = movers[rng.integers(len(movers))]
            point = rng.uniform(-0.1, 0.1, 3)
            direction = rng.normal(size=3)
            line["reflected_mass"] = [{"frame": link, "point": point.tolist(),
                                       "direction": direction.tolist()}]
            pin_out["reflected_mass"] = oracle.reflected_mass(s["q"], link, point, direction)
        inputs.append(json.dumps(line))
        expected.append(pin_out)
    run = subprocess.run(base, input="\n".join(inputs) + "\n", capture_output=True, text=True)
    lines = [line for line in run.stdout.splitlines() if line.strip()]
    if run.returncode != 0:
        problems.append(f"exit status {run.returncode}: {run.stderr.strip()[:500]}")
    if len(lines) != states:
        problems.append(f"{len(lines)} output lines for {states} input lines")

    worst = {name: 0.0 for name, _ in QUANTITIES}
    worst["reflected mass"] = 0.0
    worst["frame translation"] = 0.0
    worst["frame rotation"] = 0.0
    for k, (line, pin_out) in enumerate(zip(lines, expected)):
        out = json.loads(line)
        if "error" in out:
            problems.append(f"state {k}: {out['error']}")
            continue
        if out.get("joint_names") != names:
            problems.append(f"state {k}: joint_names {out.get('joint_names')} vs {names}")
        for name, kind in QUANTITIES:
            if name not in out:
                problems.append(f"state {k}: no {name!r} in the output")
                worst[name] = float("inf")
                continue
            ours = np.asarray(out[name], dtype=float)
            ours = ours[perm] if kind == "vector" else ours[np.ix_(perm, perm)]
            worst[name] = max(worst[name], rel_error(ours, pin_out[name]))
        if "reflected_mass" in pin_out:
            ours = (out.get("reflected_mass") or [None])[0]
            theirs = pin_out["reflected_mass"]
            if ours is None or not np.isfinite(theirs):
                same = ours is None and not np.isfinite(theirs)
                worst["reflected mass"] = max(worst["reflected mass"], 0.0 if same else np.inf)
            else:
                worst["reflected mass"] = max(worst["reflected mass"],
                                              abs(ours - theirs) / max(abs(theirs), 1e-300))
        frames = out.get("frames", {})
        for link, pose in pin_out["frames"].items():
            if link not in frames:
                continue
            worst["frame translation"] = max(worst["frame translation"], rel_error(
                np.asarray(frames[link]["translation"]), pose["translation"]))
            worst["frame rotation"] = max(worst["frame rotation"], rel_error(
                np.asarray(frames[link]["rotation"]), pose["rotation"]))

    label = spec if spec == pin_urdf else f"{spec} (Pinocchio: {pin_urdf})"
    removed = f", without {', '.join(remove)}" if remove else ""
    print(f"{label}{removed}: {len(oracle.joint_names)} joints, {states} states")
    for name, err in worst.items():
        flag = "" if err <= tol else "   <-- DISAGREES"
        print(f"  {name:<20} max relative error {err:.2e}{flag}")
        if err > tol:
            problems.append(f"{name}: max relative error {err:.3e} > {tol:.0e}")
    return problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", help="the safetrack binary")
    parser.add_argument("--urdf", help="one model (a URDF path or builtin:sawyer) instead of all")
    parser.add_argument("--pin-urdf", help="the URDF Pinocchio loads (default: --urdf; "
                        "models/sawyer.urdf for builtin:sawyer)")
    parser.add_argument("--remove-body", action="append", default=[], metavar="NAME")
    parser.add_argument("--states", type=int, default=200)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--tol", type=float, default=1e-9,
                        help="relative to each quantity's magnitude (absolute below 1)")
    args = parser.parse_args()

    if args.urdf:
        pin_urdf = args.pin_urdf or ("models/sawyer.urdf" if args.urdf == "builtin:sawyer"
                                     else args.urdf)
        models = [(args.urdf, pin_urdf, args.remove_body)]
    else:
        models = [(spec, pin or spec, remove) for spec, pin, remove in DEFAULT_MODELS]

    cmd = binary(args)
    failures = 0
    for k, (spec, pin_urdf, remove) in enumerate(models):
        problems = crosscheck(cmd, spec, pin_urdf, remove, args.states, args.seed + k, args.tol)
        for p in problems:
            print(f"  FAIL {p}")
        failures += bool(problems)
    print(f"crosscheck: {len(models) - failures} of {len(models)} models agree with Pinocchio")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
