"""Every fenced ```python block of README.md and docs/guide/python.md runs as written.

A reader pastes a page's blocks in order into one interpreter, from the repository's root
(the paths in them are relative to it): so each page's blocks run here in order as one
script, in a scratch folder that sees the repository's scenarios/, sweeps/ and models/,
so that the outputs they write (safetrack-out/, seed-grid/) do not land in the checkout.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
from conftest import REPO

PAGES = ["README.md", "docs/guide/python.md"]
FENCE = re.compile(r"^```python[^\n]*\n(.*?)^```", re.S | re.M)


def blocks(page: str) -> list[str]:
    return FENCE.findall((REPO / page).read_text())


def test_the_pages_have_python_blocks():
    for page in PAGES:
        assert blocks(page), f"{page} has no ```python block (the regex or the page changed)"


@pytest.mark.parametrize("page", PAGES)
def test_every_python_block_runs_as_written(page, tmp_path):
    for folder in ["scenarios", "sweeps", "models", "python"]:
        os.symlink(REPO / folder, tmp_path / folder)
    parts = [f"# --- {page}, block {k + 1}\n{b}" for k, b in enumerate(blocks(page))]
    script = tmp_path / "blocks.py"
    script.write_text("\n".join(parts))
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=900)
    assert done.returncode == 0, f"{page}'s python blocks failed:\n{done.stderr[-4000:]}"
