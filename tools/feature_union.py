#!/usr/bin/env python3
"""Checks that the Python wheel's build (python/, a workspace of its own) reuses the
dependencies the root workspace compiles, instead of compiling them again.

Cargo compiles a crate again when its version, its features, its profile or anything it
depends on differs between two builds. Two things keep the builds alike: python/Cargo.lock
pins the versions the root's Cargo.lock has, and crates/workspace-hack asks both builds for
the union of the features they enable. This script asks cargo for both build plans
(`--unit-graph`, an unstable flag: RUSTC_BOOTSTRAP=1 lets a stable cargo take it; it builds
nothing) and lists every shared dependency the wheel would compile differently, with the
fix. Exit 1 if there is one, 0 if none.

    tools/feature_union.py
"""

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Crates only the wheel has: built for it in any case.
WHEEL_ONLY = {"safetrack-python", "safetrack-workspace-hack"}


FIX = (". Compare their features (`cargo tree -e features -i CRATE` in both) and add the "
       "missing ones to crates/workspace-hack/Cargo.toml")


def name(unit):
    """crate@version (a path package's id may give only the version after '#')."""
    pkg_id = unit["pkg_id"]
    tail = pkg_id.split("#")[-1]
    return tail if "@" in tail else f"{pkg_id.split('#')[0].rstrip('/').split('/')[-1]}@{tail}"


def unit_graph(args, cwd):
    env = dict(os.environ, RUSTC_BOOTSTRAP="1")
    out = subprocess.run(
        ["cargo", *args, "--unit-graph", "-Z", "unstable-options"],
        cwd=cwd, env=env, check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out)["units"]


def identities(units):
    """Each unit's identity: what cargo's metadata hash covers (package, target, mode,
    features, profile) and, recursively, its dependencies' identities."""
    memo = {}

    def ident(i):
        if i not in memo:
            u = units[i]
            deps = tuple(sorted(ident(d["index"]) for d in u["dependencies"]))
            memo[i] = hash((
                name(u), u["mode"], u["target"]["name"],
                tuple(u["target"]["kind"]), tuple(sorted(u["features"])),
                # The profile's name differs between `build` (dev) and `test` (test, which
                # inherits dev); its settings are what counts.
                json.dumps({k: v for k, v in u["profile"].items() if k != "name"},
                           sort_keys=True),
                deps,
            ))
        return memo[i]

    return [ident(i) for i in range(len(units))]


def locked_versions(path):
    versions = {}
    for p in tomllib.load(open(path, "rb"))["package"]:
        versions.setdefault(p["name"], set()).add(p["version"])
    return versions


def main():
    problems = []
    root_lock = locked_versions(ROOT / "Cargo.lock")
    wheel_lock = locked_versions(ROOT / "python" / "Cargo.lock")
    for crate, versions in sorted(wheel_lock.items()):
        extra = versions - root_lock.get(crate, versions)
        if crate in root_lock and extra:
            problems.append(
                f"python/Cargo.lock has {crate} {', '.join(sorted(extra))}, the root's has "
                f"{', '.join(sorted(root_lock[crate]))}: in python/, "
                f"cargo update -p {crate}@{min(extra)} --precise {max(root_lock[crate])}"
            )

    build_units = unit_graph(["build", "--workspace"], ROOT)
    test_units = unit_graph(["test", "--workspace", "--no-run"], ROOT)
    build_ids, test_ids = identities(build_units), identities(test_units)
    # `cargo build` and `cargo test` alike: dev-dependencies ask for features too.
    twice = sorted({name(u) for u, i in zip(build_units, build_ids) if i not in set(test_ids)})
    if twice:
        problems.append(
            "`cargo build --workspace` compiles these crates other than `cargo test "
            "--workspace` does: " + ", ".join(twice) + FIX
        )
    root_ids = set(build_ids) | set(test_ids)
    root_names = {name(u) for u in build_units + test_units}
    wheel_units = unit_graph(["build"], ROOT / "python")
    wheel_ids = identities(wheel_units)
    rebuilt = sorted({
        name(u) for u, i in zip(wheel_units, wheel_ids)
        if i not in root_ids and name(u) in root_names
        and name(u).split("@")[0] not in WHEEL_ONLY
    })
    if rebuilt:
        problems.append(
            "the wheel would compile again these crates the root workspace builds: "
            + ", ".join(rebuilt) + FIX
        )
    for p in problems:
        print(f"feature_union: {p}", file=sys.stderr)
    if not problems:
        print(f"feature_union: the wheel reuses every dependency the root workspace builds "
              f"({len(wheel_units)} units, {sum(i in root_ids for i in wheel_ids)} shared)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
