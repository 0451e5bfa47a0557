#!/usr/bin/env python3
"""Metrics of one safetrack run for the reaction-law comparison (docs/reaction_law.md).

Reads DIR/log.csv (one row per control tick: log_every = 1) and prints one JSON object:

- du_steady: largest tick-to-tick |u_i - u_{i-1}| over joints in the last `--steady` s (N·m)
- force_sustained: mean normal force over the last `--hold` s (N)
- s_final: time stamp at the last tick (s)
- t_stop, s_stop: first tick after the first contact from which s never moves more than
  1e-3 s of time stamp again (the arm has stopped for good), and s there; null if s moves
- fs_min: smallest fs over the run (for the free-motion noise test)
- touches_after_first: contact onsets after the first one, an onset being a tick in
  contact after at least `--gap` s apart from the wall (the debounce keeps a bouncing
  contact within a few ms from counting as separate touches)
- onsets_raw: every apart -> in-contact transition, no debounce
"""
import argparse
import json
import sys

import numpy as np


def load(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {name: data[:, k] for k, name in enumerate(header)}


def metrics(log, steady=2.0, hold=0.5, gap=0.02):
    t = log["t"]
    dt = t[1] - t[0]
    u = np.column_stack([v for k, v in log.items() if k.startswith("u_")])
    du = np.abs(np.diff(u, axis=0)).max(axis=1)  # du[k] = max_j |u_{k+1} - u_k|
    steady_rows = t[1:] >= t[-1] - steady + dt / 2
    hold_rows = t >= t[-1] - hold + dt / 2
    s, fs = log["s"], log["fs"]
    contact = log["in_contact"] > 0.5
    out = {
        "du_steady": float(du[steady_rows].max()),
        "du_steady_joint_of_max": int(np.abs(np.diff(u, axis=0))[steady_rows].max(axis=0).argmax()),
        "force_sustained": float(log["normal_force"][hold_rows].mean()),
        "force_peak": float(log["normal_force"].max()),
        "s_final": float(s[-1]),
        "fs_min": float(fs.min()),
        "fs_final": float(fs[-1]),
    }
    first = np.argmax(contact) if contact.any() else None
    out["first_contact"] = float(t[first]) if first is not None else None
    out["t_stop"] = out["s_stop"] = None
    if first is not None:
        # Last tick at which s was more than 1e-3 away from its final value.
        moving = np.abs(s - s[-1]) > 1e-3
        moving[:first] = True
        last_moving = np.nonzero(moving)[0]
        k = last_moving[-1] + 1 if len(last_moving) else 0
        if k < len(t):
            out["t_stop"] = float(t[k])
            out["s_stop"] = float(s[k])
    onsets = np.nonzero(contact[1:] & ~contact[:-1])[0] + 1
    out["onsets_raw"] = int(len(onsets)) + (1 if contact[0] else 0)
    touches = 0
    apart_since = None
    seen_first = False
    for k in range(len(t)):
        if contact[k]:
            if not seen_first:
                seen_first = True
            elif apart_since is not None and t[k] - apart_since >= gap:
                touches += 1
            apart_since = None
        elif seen_first and apart_since is None:
            apart_since = t[k]
    out["touches_after_first"] = touches
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", help="run output directories (with log.csv)")
    ap.add_argument("--steady", type=float, default=2.0, help="steady window (s)")
    ap.add_argument("--hold", type=float, default=0.5, help="sustained-force window (s)")
    ap.add_argument("--gap", type=float, default=0.02, help="touch debounce (s)")
    ap.add_argument("--markdown", action="store_true", help="one table row per run")
    a = ap.parse_args()
    if a.markdown:
        print("| run | max abs du steady (N·m) | sustained force (N) | final s (s) | s stops at t (s) "
              "| min fs | touches after the first (debounced / raw) |")
        print("| --- | --- | --- | --- | --- | --- | --- |")
    for d in a.dirs:
        m = metrics(load(f"{d}/log.csv"), a.steady, a.hold, a.gap)
        m["run"] = d
        if a.markdown:
            t_stop = "-" if m["t_stop"] is None else f"{m['t_stop']:.2f}"
            raw = max(m["onsets_raw"] - 1, 0)
            print(f"| {d} | {m['du_steady']:.2g} | {m['force_sustained']:.2f} | {m['s_final']:.3f} "
                  f"| {t_stop} | {m['fs_min']:.3f} | {m['touches_after_first']} / {raw} |")
        else:
            json.dump(m, sys.stdout)
            sys.stdout.write("\n")


if __name__ == "__main__":
    main()
