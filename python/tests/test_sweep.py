"""Sweeps from Python equal `safetrack sweep`: `sweep_cases` + `run_case` give the rows of
the CLI's results.parquet (wall time aside), `st.sweep` writes the same table, and the Ray
example (python/examples/ray_sweep.py) on a local Ray gives the same rows."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, cli_error, run_cli

import safetrack as st

pq = pytest.importorskip("pyarrow.parquet")

# 2 × 2 × 2 = 8 cases of 1.2 s (the seed runs 5 s): tau_low 5 > tau_stop 4 makes two of
# them invalid, one random payload per grid point.
SWEEP = """\
scenario = "{seed}"

[axes]
"simulation.duration" = [1.2]
"scaling.tau_stop" = [4.0, 6.0]
"scaling.tau_low" = [2.0, 5.0]
"obstacle.point" = [[0.75, 0.0, 0.0], [0.95, 0.0, 0.0]]

[random]
n = 1
seed = 3
"plant.payload_mass" = {{ uniform = [0.0, 0.3] }}
"""

# Times of the machine, not results.
TIMED = {"wall_time_s"}


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("sweep") / "small.toml"
    path.write_text(SWEEP.format(seed=REPO / "scenarios" / "seed.toml"))
    return path


@pytest.fixture(scope="module")
def cli_table(cli, sweep_file, tmp_path_factory):
    """The CLI's results.parquet of the small sweep: (column names, rows, column types)."""
    out = tmp_path_factory.mktemp("cli-sweep")
    done = run_cli(cli, "--quiet", "sweep", "--spec", str(sweep_file), "--out", str(out),
                   "--jobs", "2")
    assert done.returncode == 0, done.stderr
    table = pq.read_table(out / "results.parquet")
    return table.column_names, table.to_pylist(), table.schema.types


def same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def assert_rows_equal(got: list[dict], want: list[dict], every_column: bool = True):
    """Rows equal, cell by cell and type by type, wall time aside. With
    `every_column=False` a row of `got` may lack columns that are null in `want`: a case
    that did not run (invalid) has no summary, the table fills those cells with nulls."""
    assert len(got) == len(want)
    for g, w in zip(got, want):
        if every_column:
            assert list(g) == list(w), f"case {w['case_id']}: columns differ"
        else:
            assert list(g) == [k for k in w if k in g], f"case {w['case_id']}: column order"
            lacking = {k: w[k] for k in w if k not in g}
            assert all(v is None for v in lacking.values()), (w["case_id"], lacking)
        diff = {k: (g[k], w[k]) for k in g if k not in TIMED and not same(g[k], w[k])}
        assert not diff, f"case {w['case_id']}: {diff}"


def test_cases_are_the_grid_and_the_draws(sweep_file):
    cases = st.sweep_cases(sweep_file)
    assert [c["case_id"] for c in cases] == list(range(8))
    # First axis slowest, last fastest; the draw after the axes.
    assert list(cases[0]["overrides"]) == ["simulation.duration", "scaling.tau_stop",
                                           "scaling.tau_low", "obstacle.point",
                                           "plant.payload_mass"]
    assert cases[1]["overrides"]["obstacle.point"] == [0.95, 0.0, 0.0]
    assert cases[2]["overrides"]["scaling.tau_low"] == 5.0
    assert cases[4]["overrides"]["scaling.tau_stop"] == 6.0
    mass = [c["overrides"]["plant.payload_mass"] for c in cases]
    # n = 1: the same draw at every grid point (common random numbers), inside the bounds.
    assert len(set(mass)) == 1 and 0.0 <= mass[0] < 0.3
    assert cases[3]["sets"][1] == "scaling.tau_stop=4.0"


def test_cases_are_made_on_demand(tmp_path):
    # 10**7 cases: len() and any case at once, no list of them built.
    big = tmp_path / "big.toml"
    big.write_text(
        "[axes]\n"
        '"scaling.tau_stop" = { from = 1.0, to = 1000.0, steps = 1000 }\n'
        '"scaling.tau_low" = { from = 0.1, to = 0.9, steps = 100 }\n'
        '"plant.payload_mass" = { from = 0.0, to = 0.5, steps = 100 }\n'
    )
    cases = st.sweep_cases(big)
    assert len(cases) == 10**7
    last = cases[-1]
    assert last["case_id"] == 10**7 - 1 and last == cases[10**7 - 1]
    assert last["overrides"]["scaling.tau_stop"] == pytest.approx(1000.0)
    assert [c["case_id"] for c in cases[5:11:3]] == [5, 8]
    first = next(iter(cases))
    assert first == cases[0] and first["overrides"]["plant.payload_mass"] == 0.0
    with pytest.raises(IndexError, match="ids run from 0 to 9999999"):
        cases[10**7]
    with pytest.raises(TypeError):
        cases["0"]


def test_run_case_rows_equal_the_cli_sweep(sweep_file, cli_table):
    names, want, _ = cli_table
    got = [st.run_case(sweep_file, c["case_id"]) for c in st.sweep_cases(sweep_file)]
    assert_rows_equal(got, want, every_column=False)
    status = [r["status"] for r in got]
    # A case that ran has every column of the table.
    assert all(list(g) == names for g in got if g["status"] == "ok")
    # The sweep is not trivial: both kinds of case are in it.
    assert status.count("invalid") == 2 and status.count("ok") == 6, status
    assert "tau_stop" in got[2]["message"]
    # The rows gathered have the CLI table's columns in its order.
    seen = {}
    for r in got:
        seen.update(dict.fromkeys(r))
    assert st.sweep_columns(sweep_file, list(reversed(seen))) == names


def test_st_sweep_writes_the_cli_table(sweep_file, cli_table, tmp_path):
    names, want, _ = cli_table
    summary = st.sweep(sweep_file, out=tmp_path, jobs=2)
    assert (summary["cases"], summary["ok"], summary["invalid"]) == (8, 6, 2)
    assert summary["done_now"] == 8 and summary["skipped"] == 0
    assert Path(summary["table"]) == tmp_path / "results.parquet"
    assert (tmp_path / "results.csv").is_file() and (tmp_path / "sweep.md").is_file()
    table = pq.read_table(tmp_path / "results.parquet")
    assert table.column_names == names
    assert_rows_equal(table.to_pylist(), want)
    # Run again: every case is in the journal, nothing runs; rows=True reads the table.
    rows = st.sweep(sweep_file, out=tmp_path, jobs=2, rows=True)
    assert_rows_equal(rows, want)
    again = st.sweep(sweep_file, out=tmp_path)
    assert again["done_now"] == 0 and again["skipped"] == 8


def test_errors_are_the_cli_lines(cli, sweep_file, tmp_path):
    missing = tmp_path / "nope.toml"
    with pytest.raises(st.MissingSweepFile) as e:
        st.sweep_cases(missing)
    assert isinstance(e.value, FileNotFoundError)
    assert str(e.value) == cli_error(cli, "sweep", "--spec", str(missing), "--out",
                                     str(tmp_path / "o"))
    bad = tmp_path / "bad.toml"
    bad.write_text('[axes]\n"scaling.tau_stp" = [3.0]\n')
    with pytest.raises(st.SweepError) as e:
        st.sweep(bad, out=tmp_path / "o2")
    assert str(e.value) == cli_error(cli, "sweep", "--spec", str(bad), "--out",
                                     str(tmp_path / "o3"))
    assert "bad.toml:2" in str(e.value)
    with pytest.raises(st.SweepError, match="no case 8; the sweep has 8"):
        st.run_case(sweep_file, 8)
    with pytest.raises(st.SweepError, match="no case -1"):
        st.run_case(sweep_file, -1)
    with pytest.raises(ValueError, match="jobs=0"):
        st.sweep(sweep_file, out=tmp_path / "o4", jobs=0)


def test_ray_example_gives_the_cli_rows(sweep_file, cli_table, tmp_path):
    pytest.importorskip("ray")
    names, want, cli_types = cli_table
    out = tmp_path / "ray.parquet"
    done = subprocess.run(
        [sys.executable, str(REPO / "python" / "examples" / "ray_sweep.py"), str(sweep_file),
         "--out", str(out), "--num-cpus", "2"],
        capture_output=True, text=True, cwd=tmp_path, timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "8 cases on Ray: 6 ok, 0 diverged, 2 invalid" in done.stdout, done.stdout
    table = pq.read_table(out)
    assert table.column_names == names
    # The same types as the Rust table (int64, double, bool, string).
    assert table.schema.types == cli_types
    assert_rows_equal(table.to_pylist(), want)
