"""The loop from Python against `safetrack run` / `compare` (the CLI): the same summary
for every scenario in scenarios/, the same log, the same comparison; the live setters."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, run_cli

import safetrack as st

SCENARIOS = sorted((REPO / "scenarios").glob("*.toml"))
# The loop's own wall-clock time differs from run to run; everything else is the same.
TIMED = {"wall_time_s"}


def without_time(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in TIMED}


@pytest.fixture(scope="module")
def cli_runs(cli, tmp_path_factory):
    """`safetrack run` of each scenario: {name: output folder}."""
    out = {}
    for path in SCENARIOS:
        d = tmp_path_factory.mktemp(path.stem)
        done = run_cli(cli, "run", "--quiet", "--scenario", str(path), "--out", str(d))
        assert done.returncode in (0, 1), done.stderr
        out[path.stem] = d
    return out


def test_there_are_scenarios():
    assert len(SCENARIOS) >= 5


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_summary_equals_the_cli(path: Path, cli_runs):
    sim = st.Simulation(st.Scenario.load(path))
    summary = sim.run()
    expected = json.loads((cli_runs[path.stem] / "summary.json").read_text())
    assert set(summary) == set(expected)
    assert without_time(summary) == without_time(expected)
    assert summary["wall_time_s"] > 0
    assert sim.summary() == summary
    assert sim.finished


def test_log_equals_the_cli(cli_runs):
    sim = st.Simulation(st.Scenario.load(REPO / "scenarios" / "seed.toml"))
    sim.run()
    log = sim.log()
    with open(cli_runs["seed"] / "log.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert list(log) == rows[0]
    table = np.array(rows[1:], dtype=float)
    for i, column in enumerate(rows[0]):
        np.testing.assert_array_equal(log[column], table[:, i], err_msg=column)
    units = json.loads((cli_runs["seed"] / "log.units.json").read_text())
    assert sim.log_units() == units


def test_log_as_arrow():
    pa = pytest.importorskip("pyarrow")
    sc = st.Scenario.load(overrides={"simulation.duration": 0.05})
    sim = st.Simulation(sc)
    sim.run()
    t = sim.log(as_arrow=True)
    assert isinstance(t, pa.Table)
    log = sim.log()
    assert t.column_names == list(log)
    np.testing.assert_array_equal(t.column("fs").to_numpy(), log["fs"])
    assert t.num_rows == 50


def test_overrides_are_the_cli_sets(cli, tmp_path):
    sets = {"scaling.enabled": False, "obstacle.point": [0.8, 0.0, 0.0],
            "scaling.law": "linear", "simulation.duration": 2.0, "controller.natural_frequency": 40}
    sim = st.Simulation(st.Scenario.load(overrides=sets))
    summary = sim.run()
    args = ["run", "--quiet", "--out", str(tmp_path)]
    for k, v in [("scaling.enabled", "false"), ("obstacle.point", "[0.8,0,0]"),
                 ("scaling.law", "linear"), ("simulation.duration", "2.0"),
                 ("controller.natural_frequency", "40")]:
        args += ["--set", f"{k}={v}"]
    assert run_cli(cli, *args).returncode == 0
    expected = json.loads((tmp_path / "summary.json").read_text())
    assert without_time(summary) == without_time(expected)
    assert summary["scaling_enabled"] is False
    assert summary["sim_duration"] == pytest.approx(2.0)


def test_tick_by_tick_equals_run():
    sc = st.Scenario.load(overrides={"simulation.duration": 0.3})
    a, b = st.Simulation(sc), st.Simulation(sc)
    first = a.tick()
    assert first["tick"] == 0 and first["t"] == 0.0
    assert first["q"].shape == (7,)
    while not a.finished:
        a.tick()
    b.run()
    assert without_time(a.summary()) == without_time(b.summary())
    assert a.ticks_done == b.ticks_done == b.total_ticks == 300
    np.testing.assert_array_equal(a.q, b.q)


def test_live_setters_take_effect():
    sc = st.Scenario.load(overrides={"simulation.duration": 2.5})
    on = st.Simulation(sc)
    off = st.Simulation(sc)
    off.set_scaling_enabled(False)
    assert not off.scaling_enabled and off.live_settings()["scaling_enabled"] is False
    s_on, s_off = on.run(), off.run()
    # Scaling on stops the time stamp at the wall; off the path goes on.
    assert s_on["final_time_stamp"] < s_off["final_time_stamp"]
    assert s_off["mean_contact_force_last_0_5s"] > s_on["mean_contact_force_last_0_5s"]

    sim = st.Simulation(sc)
    sim.set_gains(30.0, 0.9)
    sim.set_scaling_thresholds(1.0, 4.0)
    sim.set_estimator("momentum")
    sim.set_plane_offset(0.01)
    live = sim.live_settings()
    assert (live["natural_frequency"], live["damping_ratio"]) == (30.0, 0.9)
    assert (live["tau_low"], live["tau_stop"]) == (1.0, 4.0)
    assert live["estimator"] == "momentum" and live["plane_offset"] == 0.01
    sim.clear_plane_offset()
    assert sim.live_settings()["plane_offset"] is None
    # Any live setting by its [[events]] key, with the events' checks.
    sim.set("scaling.tau_low", 0.5)
    sim.set("obstacle.offset", 0.02)
    live = sim.live_settings()
    assert live["tau_low"] == 0.5 and live["plane_offset"] == 0.02
    with pytest.raises(st.ParameterError, match="scaling.tau_stop"):
        sim.set("scaling.tau_stop", 0.1)  # below tau_low: refused, old value kept
    assert sim.live_settings()["tau_stop"] == 4.0
    with pytest.raises(st.ParameterError, match="unknown key"):
        sim.set("scaling.tau_middle", 1.0)


def test_obstacle_offsets_and_the_approach_are_in_python():
    sc = st.Scenario.load(REPO / "scenarios" / "forearm.toml")
    sim = st.Simulation(sc)
    assert sim.live_settings()["obstacle_offsets"] == {"forearm": None}
    sim.set_obstacle_offset("forearm", [0.0, 0.0, 0.05])
    assert sim.live_settings()["obstacle_offsets"]["forearm"] == [0.0, 0.0, 0.05]
    r = sim.tick()
    # Before the first tick the offset is taken at once: the forearm is 5 cm higher.
    assert np.allclose(r["obstacle_offsets"]["forearm"], [0.0, 0.0, 0.05], atol=1e-12)
    a = r["approach"]["forearm"]
    assert a["gap"] > 0 and a["permissible_speed"] > 0 and a["link"] is not None
    with pytest.raises(st.ParameterError, match="no obstacle \"chest\""):
        sim.set_obstacle_offset("chest", [0.0, 0.0, 0.0])
    sim.set_obstacle_offset("forearm", None)
    assert sim.live_settings()["obstacle_offsets"]["forearm"] is None


def test_reset_replays_the_same_run():
    sim = st.Simulation(st.Scenario.load(overrides={"simulation.duration": 0.2}))
    first = sim.run()
    sim.reset()
    assert sim.ticks_done == 0 and not sim.finished and sim.log()["t"].size == 0
    assert without_time(sim.run()) == without_time(first)


def test_compare_equals_the_cli(cli, tmp_path):
    sc = st.Scenario.load(REPO / "scenarios" / "seed.toml",
                          overrides={"simulation.duration": 2.0})
    ours = tmp_path / "py"
    result = st.compare(sc, out=ours)
    theirs = tmp_path / "cli"
    done = run_cli(cli, "compare", "--quiet", "--scenario", str(REPO / "scenarios" / "seed.toml"),
                   "--set", "simulation.duration=2.0", "--out", str(theirs))
    assert done.returncode == 0, done.stderr
    assert result["folders"] == ["scaling_off", "scaling_on", "scaling_linear"]
    assert list(result["summaries"]) == ["scaling off", "scaling on", "scaling on, linear"]
    assert result["diverged"] == []
    cli_files = sorted(p.relative_to(theirs) for p in theirs.rglob("*"))
    assert sorted(p.relative_to(ours) for p in ours.rglob("*")) == cli_files
    for folder, label in zip(result["folders"], result["summaries"]):
        expected = json.loads((theirs / folder / "summary.json").read_text())
        assert without_time(result["summaries"][label]) == without_time(expected)
        assert (ours / folder / "log.csv").read_text() == (theirs / folder / "log.csv").read_text()

    def untimed(text: str) -> list[str]:
        return [line for line in text.splitlines() if not line.startswith("| wall time")]

    md = (ours / "comparison.md").read_text()
    assert untimed(md) == untimed((theirs / "comparison.md").read_text())
    assert untimed(result["table"])[0] in md


def test_compare_strategies(tmp_path):
    sc = st.Scenario.load(overrides={"simulation.duration": 1.8})
    result = st.compare(sc, out=tmp_path, strategies=["stop", "float"])
    assert result["folders"] == ["stop", "float"]
    assert (tmp_path / "stop" / "summary.json").is_file()
    header = [c.strip() for c in result["table"].splitlines()[0].strip("|").split("|")]
    assert header == ["", "stop", "float"]
