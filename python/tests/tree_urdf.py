"""A random branching tree as URDF text, for checking the dynamics on a tree that no
hand-written model shaped: several branches off one link and off the base, revolute,
continuous, prismatic and fixed joints with arbitrary axes and origins, and valid
inertias (positive principal moments obeying the triangle inequality, rotated)."""

from __future__ import annotations

import numpy as np


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def _rpy(rng: np.random.Generator) -> tuple[float, float, float]:
    return tuple(rng.uniform(-np.pi, np.pi, 3))  # type: ignore[return-value]


def _fmt(values) -> str:
    return " ".join(repr(float(x)) for x in values)


def _inertial(rng: np.random.Generator) -> str:
    mass = float(rng.uniform(0.3, 4.0))
    # Principal moments a, b, c with each below the sum of the other two.
    a, b = rng.uniform(0.01, 0.1, 2)
    c = rng.uniform(abs(a - b) + 1e-3, a + b - 1e-3)
    rot = _rotation(rng)
    inertia = (rot @ np.diag([a, b, c]) @ rot.T).tolist()
    com = rng.uniform(-0.1, 0.1, 3)
    return (
        f'<inertial><origin xyz="{_fmt(com)}" rpy="{_fmt(_rpy(rng))}"/><mass value="{mass!r}"/>'
        f'<inertia ixx="{inertia[0][0]!r}" ixy="{inertia[0][1]!r}" ixz="{inertia[0][2]!r}" '
        f'iyy="{inertia[1][1]!r}" iyz="{inertia[1][2]!r}" izz="{inertia[2][2]!r}"/></inertial>'
    )


def branching_tree(rng: np.random.Generator, links: int = 11) -> str:
    """URDF text of a tree of `links` links below `base` (parents drawn at random, so
    some links carry several children)."""
    parts = ['<?xml version="1.0"?>', '<robot name="generated_tree">', '<link name="base"/>']
    names = ["base"]
    kinds = ["revolute", "continuous", "prismatic", "revolute", "fixed"]
    for i in range(links):
        name = f"link{i}"
        # The first links hang off the base and link0 so that both branch.
        parent = names[min(i, 1)] if i < 4 else names[int(rng.integers(0, len(names)))]
        kind = kinds[int(rng.integers(0, len(kinds)))] if i > 1 else "revolute"
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        limit = ""
        if kind in ("revolute", "prismatic"):
            limit = '<limit lower="-2.5" upper="2.5" effort="100" velocity="5"/>'
        parts.append(f'<link name="{name}">{_inertial(rng)}</link>')
        parts.append(
            f'<joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="{name}"/>'
            f'<origin xyz="{_fmt(rng.uniform(-0.3, 0.3, 3))}" rpy="{_fmt(_rpy(rng))}"/>'
            f'<axis xyz="{_fmt(axis)}"/>{limit}</joint>'
        )
        names.append(name)
    parts.append("</robot>")
    return "\n".join(parts)
