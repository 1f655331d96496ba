"""Benchmarks of pedsense.crowd: ingest throughput and consensus over a large store.

Usage::

    python benchmarks/bench_crowd.py                        # both parts
    python benchmarks/bench_crowd.py --part ingest --files 400 --workers 2
    python benchmarks/bench_crowd.py --part consensus --recordings 100000

1. **Ingest** (read + identify + store): ``--files`` distinct 22 s, 100 Hz pedsense
   CSVs (simulated crossings of the paper's bridge, each file with its own extra
   noise) go through :func:`pedsense.crowd.pipeline.ingest_paths` with
   ``--workers`` local processes into a fresh SQLite store (``durable=False``).
   Run once with the default identification and once with
   ``QUICK_IDENTIFY_OPTIONS`` (``pedsense ingest --quick``: no random-response cluster
   fit and no resonant-line fit, the expensive parts of :func:`pedsense.signal.identify`).
2. **Consensus**: ``--recordings`` synthetic recordings of one bridge (16 peaks each:
   two modes seen with 80 % probability, pacing, noise) are bulk-inserted with
   ``Store.ingest_many``; then the time of ``peaks_frame`` (load) +
   :func:`pedsense.crowd.consensus` (vote) is measured (best and median of 3), blind
   and with the bridge's modal mass known (``modal_mass_kg``, the likelihood's
   mixture over each fixed pedestrian's unknown load). ``--standing-share`` of the
   recordings are declared ``standing`` (default 0: all walkers, the figure quoted
   since the first benchmark); the rest ``walking``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np

BRIDGE = {"length_m": 33.0, "flexural_rigidity_Nm2": 1.389e9, "mass_per_length_kgm": 224.0,
          "elements": 10, "damping_ratio": 0.01}


def write_files(folder: Path, n: int, n_base: int = 24, seed: int = 0) -> None:
    from pedsense.crowd.synthetic import simulate_crowd
    from pedsense.recordings.pedsense_csv import write_pedsense_csv

    base = simulate_crowd(BRIDGE, n_base, seed, duration_s=22.0)
    rng = np.random.default_rng(seed)
    t0 = datetime(2026, 1, 1, tzinfo=UTC)
    for i in range(n):
        d, rec = base[i % n_base]
        a = rec.acceleration_mps2 + 0.01 * np.std(rec.acceleration_mps2) * rng.standard_normal(
            rec.n_samples)
        ped = d["pedestrians"][0]
        side = {"pedestrians": [{"activity": ped["activity"], "pedestrian_mass_kg": ped["mass_kg"],
                                 "start_time_utc": (t0 + timedelta(minutes=10 * i)).isoformat()}]}
        write_pedsense_csv(folder / f"rec-{i:05d}.csv", rec.time_s, [a], side)


def bench_ingest(n_files: int, workers: int, modes: list[str]) -> None:
    from pedsense.crowd.aggregate import QUICK_IDENTIFY_OPTIONS
    from pedsense.crowd.pipeline import ingest_paths
    from pedsense.store import Store

    with tempfile.TemporaryDirectory(prefix="pedsense-bench-") as tmp:
        folder = Path(tmp) / "recs"
        folder.mkdir()
        t = time.perf_counter()
        write_files(folder, n_files)
        print(f"prepared {n_files} files (22 s, 100 Hz) in {time.perf_counter() - t:.1f} s")
        for mode in modes:
            opts = {} if mode == "default" else dict(QUICK_IDENTIFY_OPTIONS)
            with Store(f"sqlite:///{tmp}/{mode}.db", raw_dir=Path(tmp) / f"raw-{mode}",
                       durable=False) as store:
                store.add_bridge("bench", span_m=33.0)
                t = time.perf_counter()
                rep = ingest_paths(store, "bench", [folder], workers=workers,
                                   identify_options=opts)
                dt = time.perf_counter() - t
                t = time.perf_counter()  # the same folder again: every file stored already
                again = ingest_paths(store, "bench", [folder], workers=workers,
                                     identify_options=opts)
                dt_again = time.perf_counter() - t
            print(f"ingest [{mode} identify, {workers} workers]: {rep.stored} recordings in "
                  f"{dt:.1f} s = {rep.stored / dt:.1f} recordings/s; the same folder again "
                  f"({again.duplicates} already ingested, none read): {dt_again:.2f} s")


def bench_consensus(n_rec: int, chunk: int = 5000, keep: str | None = None,
                    standing_share: float = 0.0) -> None:
    from pedsense.crowd import CrowdPeaks, consensus
    from pedsense.signal.added_mass import uniform_modal_mass_kg
    from pedsense.store import IngestItem, PeakRow, RecordingInfo, Store

    rng = np.random.default_rng(0)
    t0 = datetime(2026, 1, 1, tzinfo=UTC)
    with tempfile.TemporaryDirectory(prefix="pedsense-bench-") as tmp:
        base = Path(keep) if keep else Path(tmp)
        base.mkdir(parents=True, exist_ok=True)
        with Store(f"sqlite:///{base}/c.db", raw_dir=base / "raw", durable=False) as store:
            have = any(b.name == "big" for b in store.list_bridges())
            if have and store.recording_count("big") != n_rec:
                raise SystemExit(f"{base}/c.db holds another number of recordings; remove it")
            if not have:
                store.add_bridge("big", span_m=33.0, notes=f"standing share {standing_share:g}")
            # a store kept before --standing-share existed has no notes: all walkers
            elif ((store.get_bridge("big").notes or "standing share 0")
                  != f"standing share {standing_share:g}"):
                raise SystemExit(f"{base}/c.db holds another --standing-share; remove it")
            t = time.perf_counter()
            for start in range(0, 0 if have else n_rec, chunk):
                items = []
                for i in range(start, min(n_rec, start + chunk)):
                    peaks = []
                    for m in (3.57, 14.34):
                        if rng.random() < 0.8:
                            peaks.append(PeakRow(m * (1 + 0.007 * rng.standard_normal()), 0.1,
                                                 30.0, "mode", 0.01))
                    fp = rng.uniform(1.6, 2.5)
                    peaks += [PeakRow(k * fp, 1.0 / k, 100.0 / k, "pacing", 0.01) for k in (1, 2, 3)]
                    peaks += [PeakRow(float(f), 0.01, float(s), "unknown", 0.05)
                              for f, s in zip(rng.uniform(1, 45, 16 - len(peaks)),
                                              rng.uniform(2, 8, 16 - len(peaks)), strict=True)]
                    info = RecordingInfo(start_time=t0 + timedelta(minutes=i), duration_s=22.0,
                                         sample_rate_hz=100.0, format="simulated",
                                         activity=("standing" if rng.random() < standing_share
                                                   else "walking"))
                    items.append(IngestItem(f"bench {i}\n".encode(), info, peaks))
                store.ingest_many("big", items)
            if not have:
                print(f"bulk-inserted {n_rec} recordings x 16 peaks in "
                      f"{time.perf_counter() - t:.1f} s")
            modal_mass = uniform_modal_mass_kg(BRIDGE["mass_per_length_kgm"], BRIDGE["length_m"])
            for label, kw in (("blind", {}),
                              (f"modal mass {modal_mass:.0f} kg known", {"modal_mass_kg": modal_mass})):
                times, loads = [], []
                for _ in range(3):
                    t = time.perf_counter()
                    frame = store.peaks_frame("big")
                    t_load = time.perf_counter() - t
                    cons = consensus(CrowdPeaks.from_frame(frame), **kw)
                    times.append(time.perf_counter() - t)
                    loads.append(t_load)
                print(f"consensus ({label}) over {frame.n_recordings} recordings "
                      f"({len(frame)} peaks, standing share {standing_share:g}): "
                      f"best {min(times):.2f} s, median {statistics.median(times):.2f} s "
                      f"(load {statistics.median(loads):.2f} s + vote "
                      f"{statistics.median(times) - statistics.median(loads):.2f} s); modes "
                      + ", ".join(f"{m.frequency_hz:.3f} Hz ({m.support})" for m in cons.modes))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--part", choices=("ingest", "consensus", "both"), default="both")
    ap.add_argument("--files", type=int, default=400, help="files to ingest (default 400)")
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    ap.add_argument("--identify", choices=("default", "fast", "both"), default="both")
    ap.add_argument("--recordings", type=int, default=100_000,
                    help="stored recordings for the consensus benchmark (default 100000)")
    ap.add_argument("--keep", default=None,
                    help="folder to keep (and reuse) the consensus benchmark's database in")
    ap.add_argument("--standing-share", type=float, default=0.0,
                    help="share of the consensus benchmark's recordings declared standing "
                         "(default 0: all walking)")
    args = ap.parse_args()
    if not 0.0 <= args.standing_share <= 1.0:
        ap.error("--standing-share must lie in [0, 1]")
    if args.part in ("ingest", "both"):
        modes = ["default", "fast"] if args.identify == "both" else [args.identify]
        bench_ingest(args.files, args.workers, modes)
    if args.part in ("consensus", "both"):
        bench_consensus(args.recordings, keep=args.keep, standing_share=args.standing_share)


if __name__ == "__main__":
    main()
