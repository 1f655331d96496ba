"""Benchmark of pedsense.store: bulk ingest throughput and the aggregation read path.

Usage::

    python benchmarks/bench_store.py                     # 100 000 recordings x 10 peaks, SQLite
    python benchmarks/bench_store.py --n 20000 --url postgresql://user@host/db

It builds a throw-away store in a temporary folder (or uses ``--url``, whose
database should be empty), ingests ``--n`` synthetic recordings of one bridge
with ``Store.ingest_many`` in chunks, and times ``Store.peaks_frame`` (what the
consensus loads). Raw files are small synthetic blobs (a few hundred bytes), so
the figure is the store's own cost, not the disk's; ``durable=False`` skips
fsync (``--durable`` to keep it).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np

from pedsense.store import IngestItem, PeakRow, RecordingInfo, Store


def make_items(n: int, n_peaks: int, seed: int = 0) -> list[IngestItem]:
    """``n`` synthetic recordings with ``n_peaks`` peaks each."""
    rng = np.random.default_rng(seed)
    t0 = datetime(2026, 1, 1, tzinfo=UTC)
    freqs = rng.uniform(1.0, 40.0, size=(n, n_peaks))
    amps = rng.uniform(0.0, 1.0, size=(n, n_peaks))
    labels = ("mode", "pacing", "harmonic", "")
    items = []
    for i in range(n):
        info = RecordingInfo(
            start_time=t0 + timedelta(seconds=37 * i),
            duration_s=22.0,
            sample_rate_hz=100.0,
            format="simulated",
            device="bench",
            activity="walking",
            pedestrian_mass_kg=70.0,
            metadata={"i": i},
        )
        peaks = [
            PeakRow(float(freqs[i, k]), float(amps[i, k]), 10.0, labels[k % 4], 0.01)
            for k in range(n_peaks)
        ]
        raw = f"synthetic recording {i}\n".encode() * 8
        items.append(IngestItem(raw, info, peaks))
    return items


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=100_000, help="recordings (default 100000)")
    ap.add_argument("--peaks", type=int, default=10, help="peaks per recording (default 10)")
    ap.add_argument("--chunk", type=int, default=5000, help="recordings per ingest_many call")
    ap.add_argument("--url", default=None, help="database URL (default: SQLite in a temp dir)")
    ap.add_argument("--durable", action="store_true", help="fsync raw files (default off)")
    ap.add_argument("--repeat", type=int, default=3, help="peaks_frame repetitions")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="pedsense-bench-") as tmp:
        url = args.url or f"sqlite:///{Path(tmp) / 'bench.db'}"
        t = time.perf_counter()
        items = make_items(args.n, args.peaks)
        t_make = time.perf_counter() - t
        store = Store(url, raw_dir=Path(tmp) / "raw", durable=args.durable)
        print(f"store: {store.backend}, {args.n} recordings x {args.peaks} peaks")
        print(
            f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} CPUs"
        )
        print(f"building the input objects: {t_make:.2f} s (not counted below)")
        store.add_bridge("bench", 33.0)

        t, c = time.perf_counter(), time.process_time()
        created = 0
        for k in range(0, len(items), args.chunk):
            created += sum(r.created for r in store.ingest_many("bench", items[k : k + args.chunk]))
        t_ingest = time.perf_counter() - t
        c_ingest = time.process_time() - c
        assert created == args.n, created
        print(
            f"bulk ingest (ingest_many, chunks of {args.chunk}, raw files + rows): "
            f"{t_ingest:.2f} s wall = {args.n / t_ingest:,.0f} recordings/s "
            f"({c_ingest:.2f} s CPU of this process)"
        )

        t = time.perf_counter()
        again = store.ingest_many("bench", items[: args.chunk])
        t_dup = time.perf_counter() - t
        assert not any(r.created for r in again)
        print(
            f"re-ingest of {len(again)} duplicates (no-op): {len(again) / t_dup:,.0f} recordings/s"
        )

        times, cpu = [], []
        for _ in range(args.repeat):
            t, c = time.perf_counter(), time.process_time()
            frame = store.peaks_frame("bench")
            times.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
        assert len(frame) == args.n * args.peaks and frame.n_recordings == args.n
        print(
            f"peaks_frame load of {len(frame):,} peaks / {frame.n_recordings:,} recordings: "
            f"median {statistics.median(times):.3f} s wall (min {min(times):.3f} s), "
            f"min {min(cpu):.3f} s CPU of this process"
        )
        t = time.perf_counter()
        half = store.peaks_frame(
            "bench", since=items[args.n // 2].info.start_time, labels=["mode", "harmonic"]
        )
        print(
            f"peaks_frame, second half, 2 labels ({len(half):,} peaks): "
            f"{time.perf_counter() - t:.3f} s"
        )
        store.close()


if __name__ == "__main__":
    main()
