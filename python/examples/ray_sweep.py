"""A sweep on Ray: one Ray task per case of a sweep file, gathered into the table
`safetrack sweep` writes (the same columns, in the same order, one row per case by
`case_id`).

    python python/examples/ray_sweep.py sweeps/seed_grid.toml --out seed-grid.parquet
    python python/examples/ray_sweep.py sweeps/seed_grid.toml --out /shared/grid.parquet \\
        --address auto                      # on a running Ray cluster (`ray start ...`)

Locally it starts a Ray of `--num-cpus` CPUs (default 2) on this machine; with
`--address auto` it joins the cluster this node belongs to. Each task calls
`safetrack.run_case(path, case_id)`, which validates and runs the case exactly as
`safetrack sweep` does (the same Rust code) and returns its row. On a cluster every node
needs the `safetrack` package and the sweep file (and the scenario files it names) at
the same absolute path, e.g. on a shared file system.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any, Dict, List

import safetrack as st


def rows_to_table(path: str, rows: List[Dict[str, Any]]):
    """The rows as a pyarrow Table with results.parquet's columns and order, sorted by
    `case_id`. A column is int64, float64, bool or string as the Rust table types it (a
    column with no value in any row, e.g. a summary field that is None throughout, is a
    string column of nulls)."""
    import pyarrow as pa

    rows = sorted(rows, key=lambda r: r["case_id"])
    seen: Dict[str, None] = {}
    for r in rows:
        seen.update(dict.fromkeys(r))
    names = st.sweep_columns(path, list(seen))
    columns = []
    for n in names:
        values = [r.get(n) for r in rows]
        if any(isinstance(v, float) for v in values):
            # A column of ints and floats is float64 in the Rust table, as in pyarrow.
            values = [float(v) if isinstance(v, int) and not isinstance(v, bool) else v
                      for v in values]
        array = pa.array(values)
        if pa.types.is_null(array.type):
            array = array.cast(pa.string())
        columns.append(array)
    return pa.Table.from_arrays(columns, names=names)


def run_on_ray(path: str, address: str | None = None, num_cpus: int = 2) -> List[Dict[str, Any]]:
    """Every case of the sweep file `path` as a Ray task; the rows in `case_id` order."""
    import ray

    path = os.path.abspath(path)
    cases = st.sweep_cases(path)  # parses and checks the sweep file before Ray starts
    if address is None:
        # No dashboard: its extra processes and port are not needed for a batch of tasks.
        ray.init(num_cpus=num_cpus, include_dashboard=False)
    else:
        ray.init(address=address)
    try:
        # A Python function (Ray does not wrap a built-in one), defined here so that Ray
        # ships it by value: a worker needs `safetrack`, not this file.
        @ray.remote(num_cpus=1)
        def run_case(path: str, case_id: int) -> Dict[str, Any]:
            import safetrack

            return safetrack.run_case(path, case_id)

        refs = [run_case.remote(path, c["case_id"]) for c in cases]
        return ray.get(refs)  # in the order of `refs`: case order
    finally:
        ray.shutdown()


def main(argv: List[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("sweep", help="the sweep file (TOML), as `safetrack sweep --spec`")
    p.add_argument("--out", default="ray-sweep.parquet",
                   help="the table (Parquet); a .csv beside it as well with --csv")
    p.add_argument("--csv", action="store_true", help="also write OUT with .csv")
    p.add_argument("--address", default=None,
                   help='a running Ray cluster: "auto" (this node\'s) or HOST:PORT; '
                        "default: start a local Ray")
    p.add_argument("--num-cpus", type=int, default=2,
                   help="CPUs of the local Ray (ignored with --address)")
    args = p.parse_args(argv)

    import pyarrow.csv
    import pyarrow.parquet as pq

    start = time.perf_counter()
    try:
        rows = run_on_ray(args.sweep, args.address, args.num_cpus)
    except st.SafetrackError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    table = rows_to_table(os.path.abspath(args.sweep), rows)
    pq.write_table(table, args.out)
    if args.csv:
        pyarrow.csv.write_csv(table, os.path.splitext(args.out)[0] + ".csv")
    status = table.column("status").to_pylist()
    counts = ", ".join(f"{status.count(s)} {s}" for s in ("ok", "diverged", "invalid"))
    print(f"{table.num_rows} cases on Ray: {counts}; {time.perf_counter() - start:.2f} s; "
          f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
