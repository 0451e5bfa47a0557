#!/usr/bin/env python3
"""Coal (the collision library shipped in Pinocchio's PyPI package `pin`) as an independent
oracle for safetrack's whole-arm contact geometry and its contact law.

For every (link primitive) x (obstacle shape) pair safetrack collides -- link: sphere, box,
capsule, cylinder (URDF's shapes; meshes are hulls and left out here); obstacle: plane,
sphere, box, capsule, cylinder (`[[obstacles]]`; meshes left out likewise) -- draws N random
poses (fixed seed) whose penetration, by coal on the exact shapes, lies in [0.1 mm, 2 cm],
and writes crates/sim/tests/fixtures/coal_contacts.json with, per pose:

- both shapes (SI units, axes along local z as URDF's) and their world poses (translation
  in m, unit quaternion x, y, z, w);
- `exact`: coal's signed distance on the true shapes, as a penetration depth (m, positive
  in contact), the unit normal pushing the link out of the obstacle (world frame:
  safetrack's convention, coal's normal from o1 = link to o2 = obstacle negated), and the
  patch normal force of the law at zero relative velocity, k * depth (N);
- `rounded`: the same on the shapes safetrack's narrow phase actually collides (see
  crates/sim/src/collision/shape.rs): a box or cylinder is a core shrunk by a margin m plus
  a sphere of radius m (coal's swept-sphere radius), m = min(0.25 * smallest half extent,
  5 mm), which rounds its edges and corners by m; spheres and capsules are exact; against a
  plane every shape is exact (safetrack uses the whole shape's support feature there).

Why k * depth is the patch force for every pair: safetrack evaluates a pair's spring once at
its deepest point's depth and splits that force between the pair's points by their depths
(collision/mod.rs, "Sharing the load"), so the patch total at zero velocity is
k * (deepest depth) whatever the number of points, and coal's penetration depth is that
deepest depth (for a plane: the support point's depth below it). The damper adds nothing at
zero relative velocity.

Run from the repository root: python3 tools/oracle/contact_fixtures.py [--check]
(--check compares with the committed fixture instead of writing it).
"""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

import coal

SEED = 20240611
N = 40
MIN_DEPTH = 1e-4  # m
MAX_DEPTH = 2e-2  # m
STIFFNESS = 5.0e3  # N/m, the law's k for the force column
MAX_MARGIN = 0.005  # m, safetrack's largest box/cylinder margin (collision/shape.rs)
# Coal's GJK/EPA stop at 1e-6 by default; tighter, so the oracle's own error is well below
# the tolerances the Rust test allows.
TOLERANCE = 1e-10

LINKS = ["sphere", "box", "capsule", "cylinder"]
OBSTACLES = ["plane", "sphere", "box", "capsule", "cylinder"]
OUT = Path("crates/sim/tests/fixtures/coal_contacts.json")


def draw_shape(kind, rng):
    """Random dimensions (m) of a shape of `kind`, sized like arm links and obstacles: every
    half extent at least 2 cm, so a 2 cm penetration never passes through a shape."""
    if kind == "plane":
        return {"kind": "plane"}
    if kind == "sphere":
        return {"kind": "sphere", "radius": rng.uniform(0.03, 0.12)}
    if kind == "box":
        return {"kind": "box", "size": list(rng.uniform(0.04, 0.3, 3))}
    # Capsule: length between the cap centres; cylinder: full length.
    return {
        "kind": kind,
        "radius": rng.uniform(0.03, 0.1),
        "length": rng.uniform(0.05, 0.3),
    }


def margin(shape):
    """Safetrack's rounding margin (m) of a box or cylinder away from planes, else 0."""
    if shape["kind"] == "box":
        return min(0.25 * 0.5 * min(shape["size"]), MAX_MARGIN)
    if shape["kind"] == "cylinder":
        return min(0.25 * min(0.5 * shape["length"], shape["radius"]), MAX_MARGIN)
    return 0.0


def coal_shape(shape, rounded):
    """Coal's geometry of `shape`; `rounded`: safetrack's core plus swept-sphere margin."""
    k = shape["kind"]
    m = margin(shape) if rounded else 0.0
    if k == "plane":
        # n . x <= d in the obstacle frame: the half-space z <= 0, as ShapeDesc::Plane.
        return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)
    if k == "sphere":
        return coal.Sphere(shape["radius"])
    if k == "capsule":
        return coal.Capsule(shape["radius"], shape["length"])
    if k == "box":
        g = coal.Box(*(np.array(shape["size"]) - 2.0 * m))
    else:
        g = coal.Cylinder(shape["radius"] - m, shape["length"] - 2.0 * m)
    if m > 0.0:
        g.setSweptSphereRadius(m)
    return g


def random_quat(rng):
    """Uniform random unit quaternion (x, y, z, w)."""
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def quat_matrix(q):
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def signed(ga, pa, gb, pb):
    """Coal's signed distance (m) and unit normal from a to b (world) of two placed shapes."""
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    req.gjk_tolerance = TOLERANCE
    req.epa_tolerance = TOLERANCE
    req.epa_max_iterations = 1000
    req.gjk_max_iterations = 1000
    res = coal.DistanceResult()
    ta = coal.Transform3s(quat_matrix(pa[1]), np.asarray(pa[0]))
    tb = coal.Transform3s(quat_matrix(pb[1]), np.asarray(pb[0]))
    d = coal.distance(ga, ta, gb, tb, req, res)
    return d, np.array(res.normal)


def bound(shape):
    """Radius (m) of a sphere about the shape frame holding the shape (0 for a plane)."""
    k = shape["kind"]
    if k == "plane":
        return 0.0
    if k == "sphere":
        return shape["radius"]
    if k == "box":
        return 0.5 * float(np.linalg.norm(shape["size"]))
    if k == "capsule":
        return shape["radius"] + 0.5 * shape["length"]
    return math.hypot(shape["radius"], 0.5 * shape["length"])


def draw_pose(link, obst, rng):
    """One pose pair with coal's exact penetration in [MIN_DEPTH, MAX_DEPTH], or None.

    The obstacle is set off from the link along a random direction u by the distance t that
    bisection finds for a random target depth (log-uniform over the range): any direction
    and orientation is reached, so faces, edges, corners, caps and rims all come up. For a
    plane, u is the plane's inward normal and the plane's origin is also slid along it.
    """
    ga, gb = coal_shape(link, False), coal_shape(obst, False)
    pa = (rng.uniform(-0.5, 0.5, 3), random_quat(rng))
    qb = random_quat(rng)
    target = math.exp(rng.uniform(math.log(MIN_DEPTH), math.log(MAX_DEPTH)))
    if obst["kind"] == "plane":
        u = -quat_matrix(qb)[:, 2]  # from the link towards the solid side
        side = rng.normal(size=3)
        side -= u * side.dot(u)
        base = pa[0] + 0.3 * side
        lo, hi = -bound(link) - 0.1, bound(link) + 0.1
    else:
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        base = pa[0]
        lo, hi = 0.0, bound(link) + bound(obst) + 0.1
    d_lo = signed(ga, pa, gb, (base + u * lo, qb))[0]
    d_hi = signed(ga, pa, gb, (base + u * hi, qb))[0]
    if not d_lo < -target < d_hi:
        return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        d = signed(ga, pa, gb, (base + u * mid, qb))[0]
        if abs(d + target) < 1e-12:
            break
        if d < -target:
            lo = mid
        else:
            hi = mid
    pb = (base + u * mid, qb)
    d, _ = signed(ga, pa, gb, pb)
    if not MIN_DEPTH <= -d <= MAX_DEPTH:
        return None  # rejected: apart or deeper than the range
    return pa, pb


def measure(link, obst, pa, pb, rounded):
    """Coal's depth (m), normal pushing the link out (world) and patch force (N)."""
    ga = coal_shape(link, rounded and obst["kind"] != "plane")
    gb = coal_shape(obst, rounded and obst["kind"] != "plane")
    d, n = signed(ga, pa, gb, pb)
    depth = -d
    return {
        "depth": depth,
        "normal": list(-n),
        "force": STIFFNESS * max(depth, 0.0),
    }


def shape_json(shape):
    """Plain floats (numpy's do not serialise)."""
    out = {}
    for k, v in shape.items():
        if isinstance(v, str):
            out[k] = v
        elif isinstance(v, list):
            out[k] = [float(x) for x in v]
        else:
            out[k] = float(v)
    return out


def pose_json(p):
    return {"translation": [float(v) for v in p[0]], "quat_xyzw": [float(v) for v in p[1]]}


def build():
    rng = np.random.default_rng(SEED)
    pairs = []
    for lk in LINKS:
        for ok in OBSTACLES:
            cases = []
            while len(cases) < N:
                link, obst = draw_shape(lk, rng), draw_shape(ok, rng)
                poses = draw_pose(link, obst, rng)
                if poses is None:
                    continue
                pa, pb = poses
                cases.append(
                    {
                        "link": shape_json(link),
                        "obstacle": shape_json(obst),
                        "link_pose": pose_json(pa),
                        "obstacle_pose": pose_json(pb),
                        "margins": [margin(link), margin(obst)] if ok != "plane" else [0.0, 0.0],
                        "exact": measure(link, obst, pa, pb, False),
                        "rounded": measure(link, obst, pa, pb, True),
                    }
                )
            pairs.append({"link": lk, "obstacle": ok, "cases": cases})
    return {
        "about": "coal (pin) contact depths, normals and patch forces; "
        "written by tools/oracle/contact_fixtures.py, checked by "
        "crates/sim/tests/coal_contact.rs",
        "coal_version": f"{coal.COAL_MAJOR_VERSION}.{coal.COAL_MINOR_VERSION}.{coal.COAL_PATCH_VERSION}",
        "seed": SEED,
        "stiffness": STIFFNESS,
        "pairs": pairs,
    }


def dump(fixture):
    """JSON with one case a line: small, and a regenerated file diffs case by case. Python's
    float repr round-trips, so the Rust side reads the very doubles coal gave."""
    head = {k: v for k, v in fixture.items() if k != "pairs"}
    lines = ["{"] + [f" {json.dumps(k)}: {json.dumps(v)}," for k, v in head.items()]
    lines.append(' "pairs": [')
    for i, p in enumerate(fixture["pairs"]):
        lines.append(f'  {{"link": "{p["link"]}", "obstacle": "{p["obstacle"]}", "cases": [')
        cases = [json.dumps(c, separators=(",", ":")) for c in p["cases"]]
        lines.append(",\n".join("   " + c for c in cases))
        lines.append("  ]}" + ("," if i + 1 < len(fixture["pairs"]) else ""))
    lines.append(" ]")
    lines.append("}")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed file")
    args = ap.parse_args()
    text = dump(build())
    if args.check:
        if OUT.read_text() != text:
            print(f"{OUT} differs from what coal gives now", file=sys.stderr)
            sys.exit(1)
        print(f"{OUT} matches")
        return
    OUT.write_text(text)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
