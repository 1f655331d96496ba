"""Simulated crowds for the crowd tests and the crowd benchmark.

A crowd is a list of independent single-pedestrian crossings of one bridge
(random activity, mass, pace, noise; see :mod:`pedsense.crowd.validate`), each
simulated with :func:`pedsense.simulate.simulate`. (The damage demonstration,
:mod:`pedsense.crowd.demo`, simulates its own crowds.)
"""

from __future__ import annotations

from collections.abc import Sequence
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

