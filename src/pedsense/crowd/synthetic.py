"""Simulated crowds for tests, benchmarks and the damage demonstration.

A crowd is a list of independent single-pedestrian crossings of one bridge
(random activity, mass, pace, noise; see :mod:`pedsense.crowd.validate`), each
simulated with :func:`pedsense.simulate.simulate`. :func:`write_crowd` writes
them as pedsense CSVs (with a sidecar giving the start time and what a phone app
would know: activity and mass, never the truth).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from pedsense.crowd.validate import crowd_scenarios


def simulate_crowd(
    bridge: dict[str, Any], n: int, seed: int | Sequence[int],
    *, duration_s: float | None = None,
) -> list[tuple[dict[str, Any], Any]]:
    """``n`` crossings of ``bridge`` (a scenario ``bridge`` table): ``(scenario, Recording)`` pairs.

    ``duration_s`` caps every record's length (walkers that have not left yet are cut).
    """
    from pedsense.simulate import Scenario, simulate

    rng = np.random.default_rng(seed)
    out = []
    for d in crowd_scenarios(bridge, n, rng):
        if duration_s is not None:
            d["simulation"]["duration_s"] = float(duration_s)
        sim = simulate(Scenario.from_dict(d))
        out.append((d, sim.recording(0)))
    return out


def write_crowd(
    folder: str | os.PathLike[str],
    crowd: Sequence[tuple[dict[str, Any], Any]],
    start_times: Sequence[datetime],
    *,
    prefix: str = "crossing",
) -> list[Path]:
    """Write each recording as ``<prefix>-<i>.csv`` (+ sidecar) in ``folder``; return the paths."""
    from pedsense.recordings.pedsense_csv import write_pedsense_csv

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i, ((d, rec), t0) in enumerate(zip(crowd, start_times, strict=True)):
        ped = d["pedestrians"][0]
        side = {"pedestrians": [{"activity": ped["activity"], "pedestrian_mass_kg": ped["mass_kg"],
                                 "start_time_utc": t0.isoformat()}]}
        p = folder / f"{prefix}-{i:05d}.csv"
        write_pedsense_csv(p, rec.time_s, [rec.acceleration_mps2], side)
        paths.append(p)
    return paths


def start_times(t0: datetime, n: int, every: timedelta) -> list[datetime]:
    """``n`` start times from ``t0`` spaced by ``every``."""
    return [t0 + k * every for k in range(n)]
