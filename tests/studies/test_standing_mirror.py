"""fig5's pedestrian-damping sweep re-runs a scenario with a custom body; at c̄/c = 1 it must be
the simulator's own record, also with a Newmark rule and solver settings that are not the
defaults (it used the defaults whatever the scenario said)."""

from __future__ import annotations

import numpy as np

from pedsense.simulate import Scenario, simulate
from pedsense.studies.standing import standing_with_damping


def test_unit_damping_scale_is_the_simulated_record():
    scen = Scenario.model_validate({
        "bridge": {"length_m": 33.0, "flexural_rigidity_Nm2": 1.389e9,
                   "mass_per_length_kgm": 224.0, "elements": 10, "damping_ratio": 0.01},
        "pedestrians": [{"activity": "standing", "mass_kg": 70.0, "position_m": 9.9}],
        "ambient": {"force_std_N": 1.0, "seed": 3},
        "simulation": {"duration_s": 3.0, "sample_rate_hz": 100.0, "solver": "iterative",
                       "newmark_beta": 0.3, "newmark_gamma": 0.6, "tolerance_N": 1e-6,
                       "max_iterations": 50},
    })
    sim = simulate(scen)
    mine = standing_with_damping(scen, 1.0)
    ref = sim.pedestrian_acceleration_mps2[0]
    assert np.max(np.abs(mine - ref)) <= 1e-12 * np.max(np.abs(ref))
    # and the setting matters: the default rule gives another record
    default = Scenario.model_validate({**scen.model_dump(), "simulation": {
        "duration_s": 3.0, "sample_rate_hz": 100.0, "solver": "iterative"}})
    assert np.max(np.abs(standing_with_damping(default, 1.0) - ref)) > 1e-6 * np.max(np.abs(ref))
