"""Simulated crowd recordings written as pedsense CSVs, shared by the crowd tests."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import pytest

from pedsense.crowd.synthetic import simulate_crowd
from pedsense.recordings.pedsense_csv import write_pedsense_csv

BRIDGE = {"length_m": 33.0, "flexural_rigidity_Nm2": 1.389e9, "mass_per_length_kgm": 224.0,
          "elements": 10, "damping_ratio": 0.01}
T0 = datetime(2026, 3, 2, 7, 0, tzinfo=UTC)
#: Cheap identification for plumbing tests (no random-response cluster fit).
FAST = {"cluster_spread_bins": 1e9}


@pytest.fixture(scope="session")
def base_crowd():
    """12 short simulated crossings (scenario, Recording) of the paper's bridge."""
    return simulate_crowd(BRIDGE, 12, 11, duration_s=12.0)


def write_variants(folder: Path, base_crowd, n: int, *, every=timedelta(hours=6),
                   seed: int = 0) -> list[Path]:
    """``n`` distinct CSVs: the base crossings cycled, each with its own extra 1 % noise."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(n):
        d, rec = base_crowd[i % len(base_crowd)]
        a = rec.acceleration_mps2
        a = a + 0.01 * np.std(a) * rng.standard_normal(a.size)
        ped = d["pedestrians"][0]
        side = {"pedestrians": [{"activity": ped["activity"], "pedestrian_mass_kg": ped["mass_kg"],
                                 "start_time_utc": (T0 + i * every).isoformat()}]}
        p = folder / f"rec-{i:04d}.csv"
        write_pedsense_csv(p, rec.time_s, [a], side)
        paths.append(p)
    return paths
