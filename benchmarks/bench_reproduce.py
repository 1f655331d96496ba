"""Wall time of each reproduction study and of ``reproduce all``.

Run:  python benchmarks/bench_reproduce.py [--workers N] [--out DIR]
Target (issue 3): ``pedsense reproduce all`` under ~3 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from pedsense.studies.common import limit_blas_threads
from pedsense.studies.registry import run_study, study_names
from pedsense.studies.report import reproduce_all


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    limit_blas_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        run_study("fig11", out / "warmup")  # imports, compiled kernels, matplotlib
        print(f"{'study':8s} {'wall (s)':>9s}")
        total = 0.0
        for name in study_names():
            tic = time.perf_counter()
            run_study(name, out / "single")
            dt = time.perf_counter() - tic
            total += dt
            print(f"{name:8s} {dt:9.2f}")
        print(f"{'sum':8s} {total:9.2f}  (sequential, one process)")
        tic = time.perf_counter()
        s = reproduce_all(out / "all", workers=args.workers)
        wall = time.perf_counter() - tic
        agree = sum(c["agrees"] for st in s["studies"] for c in st["checks"])
        n = sum(len(st["checks"]) for st in s["studies"])
        print(f"reproduce all, {args.workers} worker(s): {wall:.1f} s, {agree}/{n} checks agree")


if __name__ == "__main__":
    main()
