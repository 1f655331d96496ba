"""Benchmark: read a one-hour, 400 Hz, three-axis phone CSV (1.44 M rows) with ``read_recording``.

Target (issue 4): <= 3 s and bounded memory. Run::

    python benchmarks/bench_read.py [--runs 3] [--minutes 60] [--rate 400]

Prints the file size, the median wall (and CPU) time over the runs (the whole pipeline:
sniffing, parsing, timing checks, gravity low-pass and projection, SHA-256),
the peak Python-tracked allocation during one read (tracemalloc, covers numpy
and pandas buffers) and the process's peak resident set size.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np


def write_csv(path: Path, minutes: float, rate_hz: float, seed: int = 0) -> int:
    """A phone-like CSV: ``time (s),ax,ay,az`` with a slightly jittered clock and gravity on a tilted phone."""
    rng = np.random.default_rng(seed)
    n = int(round(minutes * 60 * rate_hz))
    t = np.arange(n) / rate_hz + rng.normal(0, 2e-6, n)
    t[0] = 0.0
    f = 1.8
    up = 2.0 * np.sin(2 * np.pi * f * t) + 0.1 * rng.standard_normal(n)
    g = 9.80665
    tilt = 0.4
    ax = 0.5 * np.sin(np.pi * f * t) + 0.05 * rng.standard_normal(n)
    ay = (g + up) * np.sin(tilt)
    az = (g + up) * np.cos(tilt)
    import pandas as pd

    frame = pd.DataFrame({"time (s)": t, "ax (m/s^2)": ax, "ay (m/s^2)": ay, "az (m/s^2)": az})
    frame.to_csv(path, index=False, float_format="%.6f")
    return n


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--minutes", type=float, default=60.0)
    ap.add_argument("--rate", type=float, default=400.0)
    args = ap.parse_args(argv)

    from pedsense.recordings import read_recording

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "hour.csv"
        t0 = time.perf_counter()
        n = write_csv(path, args.minutes, args.rate)
        print(
            f"wrote {n} rows, {path.stat().st_size / 1e6:.1f} MB in {time.perf_counter() - t0:.1f} s"
        )
        read_recording(path)  # warm-up: imports, page cache
        times, cpu = [], []
        for _ in range(args.runs):
            t0, c0 = time.perf_counter(), time.process_time()
            rec = read_recording(path)
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        tracemalloc.start()
        read_recording(path)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
        med = statistics.median(times)
        print(f"recording: {rec!r}")
        print(
            f"read time: median {med:.2f} s wall over {args.runs} runs (min {min(times):.2f}, "
            f"max {max(times):.2f}); median CPU {statistics.median(cpu):.2f} s"
        )
        print(
            f"peak traced allocation during one read: {peak / 1e6:.0f} MB; process peak RSS {rss:.0f} MB"
        )
        ok = med <= 3.0
        print(f"target <= 3 s: {'met' if ok else 'MISSED'}")
        return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
