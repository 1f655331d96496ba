"""Builders for the paper's scenarios (§3) and their parametric variants (§4).

Every study starts from :func:`paper_scenario` and changes one thing, exactly as
the paper does ("unless otherwise specified, all other parameters are
consistent with those adopted in Section 3").
"""

from __future__ import annotations

import copy
from typing import Any, Literal

from pedsense.simulate import Scenario
from pedsense.studies import paper

Activity = Literal["standing", "jumping", "walking"]
ACTIVITIES: tuple[Activity, ...] = ("standing", "jumping", "walking")


def pedestrian_dict(
    activity: Activity,
    *,
    mass_kg: float = paper.PEDESTRIAN_MASS_KG,
    position_m: float = paper.POSITION_M,
    gait: str | None = "normal",
    pacing_hz: float | None = None,
    speed_mps: float | None = None,
) -> dict[str, Any]:
    """One pedestrian entry of the scenario layout, with the paper's defaults."""
    if activity == "standing":
        return {"activity": "standing", "mass_kg": mass_kg, "position_m": position_m}
    if activity == "jumping":
        # §3.3: a single jump during 0-0.5 s, then standing at the same point
        return {"activity": "jumping", "mass_kg": mass_kg, "position_m": position_m,
                "jump_start_s": 0.0, "jumps": 1}
    if activity == "walking":
        p: dict[str, Any] = {"activity": "walking", "mass_kg": mass_kg, "start_time_s": 0.0}
        if pacing_hz is not None or speed_mps is not None:
            p.update(pacing_hz=pacing_hz, speed_mps=speed_mps)
        else:
            p["gait"] = gait or "normal"
        return p
    raise ValueError(f"unknown activity {activity!r}")


def paper_scenario_dict(
    activity: Activity,
    *,
    seed: int = 0,
    noise_level: float = 0.0,
    noise_seed: int | None = None,
    duration_s: float | None = paper.DURATION_S,
    stations_m: list[float] | None = None,
    bridge: dict[str, Any] | None = None,
    solver: str = "coupled",
    ambient_std_N: float = paper.AMBIENT_STD_N,
    **pedestrian: Any,
) -> dict[str, Any]:
    """The §3 scenario for ``activity`` as a plain dict (the TOML layout).

    Bridge of §3.1 (overridable through ``bridge``), N(0, 1) N ambient force on
    every vertical DOF (``seed``), 100 Hz, 22 s, undamped, the pedestrian of
    :func:`pedestrian_dict`. Walkers keep ``duration_s`` at 22 s, one crossing
    of 33 m at 1.5 m/s; for other gaits pass ``duration_s=None`` (one crossing).
    ``stations_m`` defaults to the pedestrian's position (9.9 m). ``ambient_std_N``: the
    ambient force's standard deviation (the paper's 1 N; 0 for a control run without it).
    """
    b = copy.deepcopy(paper.BRIDGE)
    if bridge:
        b.update(bridge)
    ped = pedestrian_dict(activity, **pedestrian)
    if stations_m is None:
        stations_m = [float(ped.get("position_m", paper.POSITION_M))]
    sim: dict[str, Any] = {"sample_rate_hz": paper.SAMPLE_RATE_HZ, "solver": solver,
                           "stations_m": list(stations_m)}
    if duration_s is not None:
        sim["duration_s"] = duration_s
    return {
        "bridge": b,
        "ambient": {"force_std_N": float(ambient_std_N), "seed": int(seed)},
        "noise": {"level": float(noise_level),
                  "seed": int(seed + 1 if noise_seed is None else noise_seed)},
        "simulation": sim,
        "pedestrians": [ped],
    }


def paper_scenario(activity: Activity, **kwargs: Any) -> Scenario:
    """:func:`paper_scenario_dict` validated as a :class:`Scenario`."""
    return Scenario.from_dict(paper_scenario_dict(activity, **kwargs), source=f"paper {activity}")
