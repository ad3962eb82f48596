"""A gait sweep mapped over a Dask cluster, writing the CSV `impactless sweep` writes.

    python examples/dask_sweep.py --vary gait.v0=0.3:0.8:11 --vary gait.s=0.2:0.35:16 \
        --out sweep.csv                              # a LocalCluster on this machine
    python examples/dask_sweep.py ... --scheduler tcp://scheduler:8786   # a real cluster

Every worker needs the `impactless` package (`pip install impactless-*.whl`, the wheel
.ci/peers builds) and, with --config, the file at the same path. Each task computes one point
with `impactless.sweep_point` (the CLI's row, by the same library function); the rows are
written in point order as they arrive, a bounded number of tasks in flight, so memory stays
bounded whatever the number of points.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from typing import Any, Optional

import impactless
from dask.distributed import Client, LocalCluster, as_completed

def point(overrides: dict[str, str], index: int, config: Optional[str], tau_max: Optional[float]) -> str:
    """One point's CSV line (runs on a worker)."""
    row = impactless.sweep_point(overrides, config=config, point=index, tau_max=tau_max)
    return impactless.sweep_line(row)


def sweep_lines(
    client: Client,
    vary: list[str],
    config: Optional[str] = None,
    tau_max: Optional[float] = None,
    in_flight: int = 256,
) -> Iterator[str]:
    """The header and every point's line, in point order, computed on `client`'s workers."""
    # The grid as the CLI makes it on the same file (both force programs unless varied or set).
    yield impactless.sweep_header(vary, config=config) + "\n"
    points = impactless.sweep_grid(vary, config=config)
    pending: dict[int, str] = {}
    futures: dict[Any, int] = {}

    def submit(i: int) -> Any:
        f = client.submit(point, points[i], i, config, tau_max, pure=False)
        futures[f] = i
        return f

    first = min(in_flight, len(points))
    done = as_completed([submit(i) for i in range(first)])
    submitted = first
    next_out = 0
    for f in done:
        pending[futures.pop(f)] = f.result()
        while next_out in pending:
            yield pending.pop(next_out)
            next_out += 1
        if submitted < len(points):
            done.add(submit(submitted))
            submitted += 1


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vary", action="append", required=True)
    ap.add_argument("--config")
    ap.add_argument("--tau-max", type=float)
    ap.add_argument("--out", required=True)
    ap.add_argument("--scheduler", help="a scheduler address; without it a LocalCluster")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    a = ap.parse_args(argv)
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        client = Client(LocalCluster(n_workers=a.workers, threads_per_worker=1))
    with client, open(a.out, "w", newline="") as out:
        for line in sweep_lines(client, a.vary, a.config, a.tau_max):
            out.write(line)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
