"""The type stubs describe the extension as it is: every class, method and property the
extension has is in `_safetrack.pyi`, and nothing more."""

from __future__ import annotations

import ast
from pathlib import Path

import safetrack as st
from safetrack import _safetrack

STUB = Path(__file__).resolve().parents[1] / "safetrack" / "_safetrack.pyi"


def public(names) -> set[str]:
    return {n for n in names if not n.startswith("_")}


def test_stub_matches_the_extension():
    tree = ast.parse(STUB.read_text())
    top = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert top == public(dir(_safetrack)) - {"errors"}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            stubbed = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
            cls = getattr(_safetrack, node.name)
            # Public names exactly; a stubbed special method (`__len__`, ...) must exist.
            assert public(stubbed) == public(dir(cls)), node.name
            assert all(hasattr(cls, n) for n in stubbed - {"__init__"}), node.name
    assert (STUB.parent / "py.typed").is_file()


def test_docstrings():
    for cls in (st.Model, st.Scenario, st.Simulation):
        assert cls.__doc__
        for name in public(dir(cls)):
            assert getattr(cls, name).__doc__, f"{cls.__name__}.{name} has no docstring"
    assert st.compare.__doc__ and st.builtin_urdf.__doc__
    for f in (st.sweep, st.sweep_cases, st.run_case, st.sweep_columns):
        assert f.__doc__, f.__name__
