"""``integrate`` (the library entry the studies and verification use) refuses what it cannot
integrate in one line, instead of returning NaN, zeros or an extrapolated force."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pedsense.errors import InputError
from pedsense.model import Footbridge, standing_sdof
from pedsense.simulate import Scenario
from pedsense.simulate.solver import Agent, integrate

N = 10


def _agent(position=4.0, force=0.0, n=N):
    return Agent(standing_sdof(60.0), np.full(n, position), np.zeros(n), np.ones(n, bool),
                 np.full(n, force))


@pytest.mark.parametrize("kwargs, says", [
    ({"dt": 0.0}, "the integration step dt must be a positive number of seconds, got 0.0"),  # NaN
    ({"dt": math.nan}, "dt must be a positive number of seconds, got nan"),  # NaN everywhere
    ({"dt": -1e-3}, "got -0.001"),  # ran backwards, silently
    ({"substeps": 0}, "substeps must be an integer >= 1, got 0"),  # all zeros
    ({"n_out": 0}, "n_out must be an integer >= 2, got 0"),  # numpy's 'negative dimensions'
    ({"beta": 0.0}, "Newmark beta must be in (0, 0.5], got 0.0"),  # NaN
    ({"gamma": 0.4}, "Newmark gamma must be between 0.5 and 1, got 0.4"),
    ({"agents": [_agent(position=40.0)]},  # the Hermite cubic extrapolated past the support
     "agent 0 touches the bridge at x = 40 m (step 0), off the span [0, 33] m"),
    ({"agents": [_agent(force=math.nan)]}, "agent 0: force_N holds NaN or inf"),
    ({"agents": [_agent(n=N - 1)]}, "agent 0: position_m has shape (9,), expected (10,)"),
    ({"ambient_N": np.full((N, 9), math.nan)}, "ambient_N contains NaN or infinite values"),
    ({"initial_modal_displacement": np.full(20, math.inf)}, "initial modal state must be finite"),
])
def test_impossible_integration_requests_are_one_line_input_errors(kwargs, says):
    args = {"dt": 1e-3, "substeps": 1, "n_out": N, "agents": [_agent()], **kwargs}
    agents = args.pop("agents")
    with pytest.raises(InputError) as exc:
        integrate(Footbridge(), agents, **args)
    assert says in str(exc.value) and "\n" not in str(exc.value)


def test_an_agent_off_the_span_but_not_touching_it_is_fine():
    n = N
    agent = Agent(standing_sdof(60.0), np.full(n, 40.0), np.zeros(n), np.zeros(n, bool),
                  np.zeros(n))
    res = integrate(Footbridge(), [agent], dt=1e-3, substeps=1, n_out=n)
    assert np.all(res.contact_force_N == 0)


def test_a_walker_eq3_cannot_model_is_refused_when_the_scenario_loads():
    """Eq. (3) gives m = 97.082 + 0.275 M - 37.518 f_p = -28.7 kg for 20 kg at 3.5 Hz (both in
    their own ranges): the scenario loaded and simulate failed later without naming the walker."""
    with pytest.raises(InputError) as exc:
        Scenario.from_dict({"pedestrians": [{"activity": "walking", "mass_kg": 20.0,
                                             "pacing_hz": 3.5, "speed_mps": 3.0}]})
    assert str(exc.value) == ("scenario: pedestrians[0]: Eq. (3) gives a non-positive walking "
                              "mass (-28.7 kg) for 20.0 kg at 3.5 Hz")
