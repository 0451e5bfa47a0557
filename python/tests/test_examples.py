"""The quickstart runs as documented and draws its figure."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import REPO


def test_quickstart_reproduces_the_seed_comparison(tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "quickstart.png"
    done = subprocess.run([sys.executable, str(REPO / "python" / "examples" / "quickstart.py"),
                           "--out", str(png)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = {line.split("  ")[0]: line.split() for line in done.stdout.splitlines()}
    onsets = lines["contact onsets"]
    # The README's seed figures: one touch with scaling off, a few with second_order,
    # many more with the linear law's limit cycle.
    off, on, linear = (int(x) for x in onsets[-3:])
    assert off == 1 and on < linear
