#!/usr/bin/env python3
"""MuJoCo's RK4 step of the seed's arm and contact, side by side with `safetrack bench`.

    pip install mujoco            # MuJoCo from PyPI, an oracle like Pinocchio, not a dependency
    python3 tools/oracle/bench_mujoco.py --safetrack target/release/safetrack [--rounds 3]

The model is the URDF safetrack loads (default models/sawyer.urdf, the head removed as in
the seed scenario), compiled by MuJoCo's own URDF importer, with the seed's contact: a
0.03 m sphere at the `right_hand` frame (0.0245 m along right_l6's z) against the plane
x = 0.75 m facing the robot, stiffness 1e5 N/m and damping 1e3 N·s/m as a direct solref,
μ = 0.5. The link shapes of the URDF are left out of collision, as in the seed, which has no
obstacle but its wall. Integrator RK4, h = 0.1 ms; the state is the seed's (scaling off) at
t = 2 s, pressing on the wall, the joint torques held at gravity compensation.

MuJoCo's time per step is that of `mujoco.rollout` (its C loop, no Python per step): 2000
one-step rollouts from the state, as `plant_step_ns` sets the state before each step, the
best of `--passes`. Rounds alternate MuJoCo and `safetrack bench`
so that both see the same load; it prints one JSON object: each round's MuJoCo ns per step,
safetrack's `plant_step_ns`, and their ratio, and the median ratio.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np

# The seed at t = 2 s with scaling off (the state of `plant_step_ns`): q (rad), from a
# `safetrack run --set scaling.enabled=false` log.csv row t = 2.0.
PRESSING_Q = [
    -0.0024306485713027977,
    -0.5921283875094712,
    -0.0638989872151653,
    1.1688699943348833,
    -0.7713449531555172,
    -1.821367622636852,
    0.9585603146564878,
]
STEPS = 2000


def urdf_without(path, removed):
    """The URDF's text without the links in `removed` and their subtrees (the links below
    them, and every joint touching a removed link)."""
    tree = ET.parse(path)
    root = tree.getroot()
    removed = set(removed)
    joints = [j for j in root if j.tag == "joint"]
    grew = True
    while grew:
        grew = False
        for j in joints:
            if j.find("parent").get("link") in removed and j.find("child").get("link") not in removed:
                removed.add(j.find("child").get("link"))
                grew = True
    for el in list(root):
        if el.tag == "link" and el.get("name") in removed:
            root.remove(el)
        elif el.tag == "joint" and el.find("child").get("link") in removed:
            root.remove(el)
    return ET.tostring(root, encoding="unicode")


def build(urdf, removed):
    import mujoco

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "arm.urdf")
        with open(path, "w") as f:
            f.write(urdf_without(urdf, removed))
        spec = mujoco.MjSpec.from_file(path)
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.timestep = 1e-4
    for geom in spec.geoms:
        geom.contype = 0
        geom.conaffinity = 0
    hand = spec.body("right_l6")
    if hand is None:
        sys.exit("bench_mujoco.py: the URDF has no link right_l6 (the seed's hand)")
    contact = dict(
        contype=1,
        conaffinity=1,
        condim=3,
        friction=[0.5, 0.005, 0.0001],
        solref=[-1e5, -1e3],
    )
    hand.add_geom(
        type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.03, 0, 0], pos=[0, 0, 0.0245], **contact
    )
    # The plane's normal is its local +z: turned -90° about y it faces -x, the robot.
    spec.worldbody.add_geom(
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[1, 1, 0.01],
        pos=[0.75, 0, 0],
        quat=[0.5**0.5, 0, -(0.5**0.5), 0],
        **contact,
    )
    for joint in spec.joints:
        act = spec.add_actuator()
        act.target = joint.name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.gear = [1, 0, 0, 0, 0, 0]
    model = spec.compile()
    if model.nq != len(PRESSING_Q):
        sys.exit(f"bench_mujoco.py: the model has {model.nq} joints, the seed's state 7")
    return model


def mujoco_step_ns(model, passes):
    import mujoco
    from mujoco import rollout

    data = mujoco.MjData(model)
    data.qpos[:] = PRESSING_Q
    mujoco.mj_forward(model, data)
    ncon = data.ncon
    gravity = data.qfrc_bias.copy()
    size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    state = np.zeros(size)
    mujoco.mj_getState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    # STEPS rollouts of one step each, all from the same state: every step presses on the
    # wall as every `plant_step_ns` call does (one long rollout would leave the wall, and
    # a step without a contact is cheaper).
    initial = np.tile(state, (STEPS, 1))
    control = np.tile(gravity, (STEPS, 1, 1))
    best = float("inf")
    for _ in range(passes):
        start = time.perf_counter()
        rollout.rollout(model, data, initial, control, nstep=1)
        best = min(best, (time.perf_counter() - start) / STEPS * 1e9)
    return best, ncon


def safetrack_plant_step_ns(exe):
    out = subprocess.run([exe, "bench", "--quiet"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)["plant_step_ns"]


def main():
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--urdf", default=os.path.join(repo, "models", "sawyer.urdf"))
    ap.add_argument("--remove-body", action="append", default=None)
    ap.add_argument("--safetrack", help="a safetrack binary to time beside MuJoCo")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--passes", type=int, default=20)
    args = ap.parse_args()
    try:
        import mujoco
    except ImportError:
        sys.exit("bench_mujoco.py: needs MuJoCo: pip install mujoco")
    model = build(args.urdf, set(args.remove_body or ["head"]))
    rounds = []
    for _ in range(args.rounds):
        ns, ncon = mujoco_step_ns(model, args.passes)
        row = {"mujoco_rk4_step_ns": round(ns, 1), "mujoco_contacts": ncon}
        if args.safetrack:
            ours = safetrack_plant_step_ns(args.safetrack)
            row["plant_step_ns"] = ours
            row["ratio"] = round(ours / ns, 3)
        rounds.append(row)
    result = {"mujoco_version": mujoco.__version__, "rounds": rounds}
    if args.safetrack:
        result["median_ratio"] = statistics.median(r["ratio"] for r in rounds)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
