#!/usr/bin/env python3
"""The seed scenario's comparison from Python: trajectory scaling off, on (the default
`second_order` law) and on with the seed's `linear` law, the figures of the README's
table, and the contact force and time stamp plotted with matplotlib.

    python python/examples/quickstart.py [--out quickstart.png] [--compare-out DIR]

`--compare-out DIR` also writes what `safetrack compare` writes (every run's files, the
overlays, comparison.md) through `st.compare`.
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")  # a file, no window: runs headless too
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import safetrack as st  # noqa: E402

# The comparison's three columns: what each sets on the seed (as `safetrack compare`).
RUNS = {
    "scaling off": {"scaling.enabled": False},
    "scaling on": {"scaling.enabled": True},
    "scaling on, linear": {"scaling.enabled": True, "scaling.law": "linear"},
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="quickstart.png")
    ap.add_argument("--compare-out")
    args = ap.parse_args()

    logs, summaries = {}, {}
    for label, overrides in RUNS.items():
        sim = st.Simulation(st.Scenario.load(overrides=overrides))
        summaries[label] = sim.run()  # the GIL is released while it runs
        logs[label] = sim.log()

    rows = [
        ("first contact (s)", lambda s: f"{s['first_contact_time']:.2f}"),
        ("peak normal force (N)", lambda s: f"{s['peak_contact_force']:.0f}"),
        ("sustained force, last 0.5 s (N)", lambda s: f"{s['mean_contact_force_last_0_5s']:.1f}"),
        ("largest tick torque jump (N·m)", lambda s: f"{s['max_tick_torque_jump']:.1f}"),
        ("contact onsets", lambda s: str(s["contact_onsets"])),
        ("final time stamp (s)", lambda s: f"{s['final_time_stamp']:.2f}"),
    ]
    print(f"{'':34}" + "".join(f"{label:>20}" for label in RUNS))
    for name, cell in rows:
        print(f"{name:34}" + "".join(f"{cell(summaries[label]):>20}" for label in RUNS))

    fig, (force, stamp) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for label, log in logs.items():
        force.plot(log["t"], log["normal_force"], label=label)
        stamp.plot(log["t"], log["s"], label=label)
    force.set_ylabel("normal contact force (N)")
    stamp.set_ylabel("time stamp s (s)")
    stamp.set_xlabel("time t (s)")
    force.legend()
    for ax in (force, stamp):
        ax.grid(alpha=0.3)
    t = logs["scaling on"]["t"]
    force.set_xlim(float(np.min(t)), float(np.max(t)))
    fig.suptitle("The seed scenario: trajectory scaling off and on")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")

    if args.compare_out:
        result = st.compare(st.Scenario.seed(), out=args.compare_out)
        print(result["table"])
        print(f"wrote {args.compare_out}")


if __name__ == "__main__":
    main()
