"""Shared fixtures: the repository, the `safetrack` CLI (the reference the bindings must
agree with), Pinocchio oracles (tools/oracle/pinocchio_oracle.py) and a generated
branching tree."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools" / "oracle"))
sys.path.insert(0, str(Path(__file__).resolve().parent))


def _target_dir() -> Path:
    meta = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        cwd=REPO, check=True, capture_output=True, text=True,
    )
    return Path(json.loads(meta.stdout)["target_directory"])


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `safetrack` binary: $SAFETRACK_BIN, else target/debug/safetrack (built)."""
    env = os.environ.get("SAFETRACK_BIN")
    if env:
        return Path(env)
    path = _target_dir() / "debug" / "safetrack"
    subprocess.run(["cargo", "build", "-q", "-p", "safetrack"], cwd=REPO, check=True)
    return path


def run_cli(cli: Path, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *args], capture_output=True, text=True, cwd=cwd)


def cli_error(cli: Path, *args: str, cwd: Path | None = None) -> str:
    """The one-line message the CLI prints for a bad input, without its `error: `."""
    out = run_cli(cli, *args, cwd=cwd)
    assert out.returncode == 2, (out.returncode, out.stdout, out.stderr)
    lines = [line for line in out.stderr.splitlines() if line.startswith("error: ")]
    assert len(lines) == 1, out.stderr
    return lines[0][len("error: "):]


@pytest.fixture(scope="session")
def sawyer_urdf(tmp_path_factory) -> Path:
    """builtin:sawyer's URDF text, from the bindings, as a file Pinocchio can read."""
    import safetrack as st

    path = tmp_path_factory.mktemp("sawyer") / "sawyer.urdf"
    path.write_text(st.builtin_urdf("sawyer"))
    return path


@pytest.fixture(scope="session")
def tree_urdf(tmp_path_factory) -> Path:
    from tree_urdf import branching_tree

    path = tmp_path_factory.mktemp("tree") / "tree.urdf"
    path.write_text(branching_tree(np.random.default_rng(12)))
    return path
