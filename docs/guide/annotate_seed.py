"""Draws docs/guide/seed_annotated.png from one `safetrack run` folder.

    safetrack run --out seed-run
    python3 docs/guide/annotate_seed.py seed-run docs/guide/seed_annotated.png

Reads the run's log.csv, summary.json and scenario.toml (tau_low, tau_stop) and draws
the contact force, the external-torque estimate against the thresholds, and the time
stamp with its rate, with labels at the moments what-the-numbers-mean.md describes.
Needs matplotlib (pip install matplotlib).
"""

import csv
import json
import sys
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(run_dir: Path, out: Path) -> None:
    with open(run_dir / "log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    summary = json.loads((run_dir / "summary.json").read_text())
    scenario = tomllib.loads((run_dir / "scenario.toml").read_text())
    tau_low = scenario["scaling"]["tau_low"]
    tau_stop = scenario["scaling"]["tau_stop"]

    def col(name):
        return [float(r[name]) for r in rows]

    t = col("t")
    t_contact = summary["first_contact_time"]
    end = t[-1]

    fig, (ax_f, ax_tau, ax_s) = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    fig.subplots_adjust(left=0.09, right=0.97, top=0.95, bottom=0.07, hspace=0.18)

    # Contact force: the impact peak, then the sustained force.
    ax_f.plot(t, col("normal_force"), color="tab:red", lw=0.8, label="normal_force (true)")
    ax_f.set_ylabel("force (N)")
    law = scenario["scaling"]["law"]
    ax_f.set_title(f"Seed scenario, scaling on, law {law} (safetrack run)", fontsize=11)
    peak = summary["peak_contact_force"]
    t_peak = t[col("normal_force").index(max(col("normal_force")))]
    ax_f.annotate(
        f"first contact {t_contact:.2f} s,\npeak_contact_force {peak:.0f} N",
        xy=(t_peak, peak),
        xytext=(t_peak + 1.1, peak * 0.62),
        arrowprops=dict(arrowstyle="->"),
        fontsize=9,
    )
    sustained = summary["mean_contact_force_last_0_5s"]
    ax_f.axvspan(end - 0.5, end, color="0.9")
    ax_f.annotate(
        f"last 0.5 s: mean_contact_force_last_0_5s {sustained:.1f} N",
        xy=(end - 0.25, sustained),
        xytext=(2.35, peak * 0.45),
        arrowprops=dict(arrowstyle="->"),
        fontsize=9,
    )
    ax_f.text(
        t_contact + 0.5,
        peak * 0.3,
        f"contact_onsets {summary['contact_onsets']}",
        fontsize=9,
    )
    ax_f.legend(loc="upper left", fontsize=8)

    # The estimate the scaling reads, against the thresholds.
    ax_tau.plot(t, col("tau_ext_norm"), color="tab:blue", lw=0.8, label="tau_ext_norm ‖τ̂ext‖ (seed estimate)")
    ax_tau.plot(t, col("tau_true_norm"), color="0.5", lw=0.8, label="tau_true_norm ‖Jᵀ F‖ (truth)")
    ax_tau.axhline(tau_low, color="tab:green", ls="--", lw=1)
    ax_tau.axhline(tau_stop, color="tab:purple", ls="--", lw=1)
    ax_tau.text(0.05, tau_low + 0.3, f"tau_low {tau_low:g} N·m: full speed below", fontsize=8, color="tab:green")
    ax_tau.text(0.05, tau_stop + 0.3, f"tau_stop {tau_stop:g} N·m: stop here, reverse above", fontsize=8, color="tab:purple")
    ax_tau.set_ylim(0, max(14.0, tau_stop * 2.3))
    ax_tau.set_ylabel("torque norm (N·m)")
    est_end = float(rows[-1]["tau_ext_norm"])
    true_end = float(rows[-1]["tau_true_norm"])
    ax_tau.annotate(
        f"at rest in contact the estimate settles\non tau_stop ({est_end:.1f} N·m): fs = 0 there",
        xy=(end - 1.5, est_end),
        xytext=(end - 2.8, tau_stop * 0.5),
        arrowprops=dict(arrowstyle="->"),
        fontsize=8,
    )
    ax_tau.annotate(
        f"the true torque, {true_end:.1f} N·m: the seed estimate\nalso holds the tracking error",
        xy=(end - 0.8, true_end),
        xytext=(end - 2.4, tau_stop * 1.7),
        arrowprops=dict(arrowstyle="->"),
        fontsize=8,
    )
    ax_tau.legend(loc="upper left", fontsize=8)

    # The time stamp and its rate.
    ax_s.plot(t, t, color="0.6", lw=0.8, ls=":", label="t (nominal)")
    ax_s.plot(t, col("s"), color="tab:blue", lw=1.2, label="s (time stamp, s)")
    ax_s.plot(t, col("fs"), color="tab:orange", lw=0.8, label="fs = ṡ (rate)")
    ax_s.axvline(t_contact, color="tab:red", lw=0.6, ls="--")
    s_end = summary["final_time_stamp"]
    ax_s.annotate(
        f"s stops: the desired motion is frozen\n(final_time_stamp {s_end:.2f} s)",
        xy=(end - 1.0, s_end),
        xytext=(end - 2.1, s_end + 1.4),
        arrowprops=dict(arrowstyle="->"),
        fontsize=9,
    )
    ax_s.annotate(
        "fs falls from 1 towards 0\n(|s̈| at most scaling.rate)",
        xy=(t_contact + 0.1, 0.4),
        xytext=(t_contact + 1.0, 1.2),
        arrowprops=dict(arrowstyle="->"),
        fontsize=9,
    )
    ax_s.set_ylim(-0.2, end + 0.2)
    ax_s.set_xlabel("t (s)")
    ax_s.set_ylabel("s (s), fs")
    ax_s.legend(loc="upper left", fontsize=8)
    for ax in (ax_f, ax_tau, ax_s):
        ax.grid(alpha=0.3)
        ax.set_xlim(0, end)
    fig.savefig(out, dpi=80)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(Path(sys.argv[1]), Path(sys.argv[2]))
