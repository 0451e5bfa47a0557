#!/usr/bin/env python3
"""The Python bindings' speed, side by side with what they wrap and with Pinocchio's
Python bindings, in one run on one machine (a benchmark, not a test: it prints figures).

    python python/bench/bench.py [--bin PATH/TO/safetrack] [--states 1000]

1. One `Model.inverse_dynamics` call from Python vs one `pinocchio.rnea` call from Python
   (builtin:sawyer without its head, same random states), ns per call, best of 20 passes.
2. `inverse_dynamics_batch` on N states, ns per state, vs the Rust per-state time that
   `safetrack bench` prints (`rnea_ns`); the same for crba and aba.
3. `Simulation.run()` of the seed scenario vs `safetrack run`'s `wall_time_s` (the loop
   alone in both), best of 10 each, interleaved.

Needs numpy, pin, and the safetrack package installed; the CLI from --bin, $SAFETRACK_BIN
or target/release/safetrack.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import safetrack as st

REPO = Path(__file__).resolve().parents[2]
RUNS = 10  # seed runs of each side
sys.path.insert(0, str(REPO / "tools" / "oracle"))


def best_ns(calls: int, passes: int, f) -> float:
    best = float("inf")
    for _ in range(passes):
        t0 = time.perf_counter_ns()
        f()
        best = min(best, (time.perf_counter_ns() - t0) / calls)
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.environ.get("SAFETRACK_BIN"))
    ap.add_argument("--states", type=int, default=1000)
    ap.add_argument("--passes", type=int, default=20)
    args = ap.parse_args()
    cli = args.bin or str(Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
                          / "release" / "safetrack")

    import pinocchio as pin
    from pinocchio_oracle import GRAVITY, Oracle, permutation

    m = st.Model.load("builtin:sawyer")
    m.remove_body("head")
    m.gravity = GRAVITY
    with tempfile.TemporaryDirectory() as tmp:
        urdf = Path(tmp) / "sawyer.urdf"
        urdf.write_text(st.builtin_urdf("sawyer"))
        oracle = Oracle(urdf, ["head"], GRAVITY)
    pm, pd = oracle.model, oracle.data
    perm = permutation(m.joint_names, oracle.joint_names)
    rng = np.random.default_rng(1)
    n, dof = args.states, m.dof
    Q = rng.uniform(-3, 3, (n, dof))
    V = rng.uniform(-2, 2, (n, dof))
    A = rng.uniform(-5, 5, (n, dof))
    T = rng.uniform(-5, 5, (n, dof))
    Qp, Vp, Ap = (np.ascontiguousarray(X[:, perm]) for X in (Q, V, A))
    # The same numbers from both: the comparison is of like with like.
    assert np.allclose(m.inverse_dynamics(Q[0], V[0], A[0])[perm],
                       pin.rnea(pm, pd, Qp[0], Vp[0], Ap[0]), atol=1e-9)

    rows_q, rows_v, rows_a = list(Q), list(V), list(A)
    rows_qp, rows_vp, rows_ap = list(Qp), list(Vp), list(Ap)

    def ours_single():
        f = m.inverse_dynamics
        for q, v, a in zip(rows_q, rows_v, rows_a):
            f(q, v, a)

    def pin_single():
        f = pin.rnea
        for q, v, a in zip(rows_qp, rows_vp, rows_ap):
            f(pm, pd, q, v, a)

    def loop_only():
        for _ in zip(rows_q, rows_v, rows_a):
            pass

    single = best_ns(n, args.passes, ours_single)
    pinocchio = best_ns(n, args.passes, pin_single)
    overhead = best_ns(n, args.passes, loop_only)
    batch = {
        "rnea": best_ns(n, args.passes, lambda: m.inverse_dynamics_batch(Q, V, A)),
        "crba": best_ns(n, args.passes, lambda: m.mass_matrix_batch(Q)),
        "aba": best_ns(n, args.passes, lambda: m.forward_dynamics_batch(Q, V, T)),
    }

    rust = json.loads(subprocess.run([cli, "bench", "--remove-body", "head"], check=True,
                                     capture_output=True, text=True).stdout)

    # Interleaved, so that both see the same load of a shared machine.
    sc = st.Scenario.seed()
    py_wall, cli_wall = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(RUNS):
            py_wall.append(st.Simulation(sc).run()["wall_time_s"])
            subprocess.run([cli, "run", "--quiet", "--out", tmp], check=True,
                           capture_output=True)
            cli_wall.append(json.loads((Path(tmp) / "summary.json").read_text())["wall_time_s"])

    print(f"builtin:sawyer without its head ({dof} joints), {n} random states, "
          f"best of {args.passes} passes; Pinocchio {pin.__version__}, numpy {np.__version__}")
    print(f"single call from Python, ns/call (Python loop {overhead:.0f} ns included):")
    print(f"  safetrack Model.inverse_dynamics {single:8.0f}")
    print(f"  pinocchio.rnea                   {pinocchio:8.0f}   "
          f"(safetrack/pinocchio {single / pinocchio:.2f})")
    print("batched call, ns/state, vs `safetrack bench` (Rust, ns/call):")
    for name, key in (("rnea", "rnea_ns"), ("crba", "crba_ns"), ("aba", "aba_ns")):
        r = rust[key]
        print(f"  {name:<5} batch {batch[name]:7.0f}   Rust {r:7.0f}   ratio {batch[name] / r:.2f}")
    py_best, cli_best = min(py_wall), min(cli_wall)
    print(f"seed run, the loop's wall time (s), best of {RUNS}, interleaved:")
    print(f"  Simulation.run() {py_best:.4f}   safetrack run {cli_best:.4f}   "
          f"ratio {py_best / cli_best:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
