"""Simulation: scenarios, Newmark kernels, the coupled and iterative interaction solvers.

Typical use (the dict has the layout of a scenario TOML file, ``docs/simulation.md``)::

    from pedsense.simulate import Scenario, simulate

    scenario = Scenario.from_dict({
        "simulation": {"duration_s": 22.0},
        "pedestrians": [{"activity": "standing", "mass_kg": 60.0, "position_m": 9.9}],
    })
    sim = simulate(scenario)      # a Simulation: every output of the run
    rec = sim.recording()         # pedestrian 0's phone, a pedsense.recordings.Recording

:class:`Scenario` is made of :class:`BridgeConfig`, :class:`AmbientConfig`,
:class:`NoiseConfig`, :class:`SimulationConfig` and a list of :class:`StandingConfig`,
:class:`JumpingConfig` or :class:`WalkingConfig` (told apart by their ``activity``).
"""

from pedsense.simulate.scenario import (
    AmbientConfig,
    BridgeConfig,
    JumpingConfig,
    NoiseConfig,
    Scenario,
    SimulationConfig,
    StandingConfig,
    WalkingConfig,
)
from pedsense.simulate.solver import Simulation, simulate

__all__ = [
    "AmbientConfig",
    "BridgeConfig",
    "JumpingConfig",
    "NoiseConfig",
    "Scenario",
    "Simulation",
    "SimulationConfig",
    "StandingConfig",
    "WalkingConfig",
    "simulate",
]
