"""What a newcomer to the Python API reaches from the package ``__init__`` files.

docs/python-api.md imports these names from the packages; before, ``coupled_modes``, the
scenario tables and the store-side crowd functions had to be fished out of submodules.
"""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

PACKAGES = ("pedsense.model", "pedsense.simulate", "pedsense.signal", "pedsense.recordings",
            "pedsense.crowd", "pedsense.store")


@pytest.mark.parametrize("name", PACKAGES)
def test_every_exported_name_resolves(name):
    package = importlib.import_module(name)
    missing = [n for n in package.__all__ if not hasattr(package, n)]
    assert missing == []
    assert package.__doc__ and package.__doc__.strip()


def test_the_model_package_gives_the_coupled_frequencies():
    from pedsense.model import (
        PAPER_BRIDGE,
        CoupledModes,
        Footbridge,
        coupled_modes,
        crossing_frequencies_hz,
        standing_sdof,
    )
    from pedsense.model.coupled_modes import coupled_modes as defined

    assert coupled_modes is defined
    bridge = Footbridge(**PAPER_BRIDGE)
    modes = coupled_modes(bridge, [(standing_sdof(60.0), 9.9)])
    assert isinstance(modes, CoupledModes)
    # GUIDE §4: a 60 kg person standing at 9.9 m lowers f_b1 to 3.568 Hz (3.560 undamped)
    assert round(float(modes.frequencies_hz[0]), 3) == 3.568
    assert round(float(modes.undamped_frequencies_hz[0]), 3) == 3.560
    assert crossing_frequencies_hz.__module__ == "pedsense.model.coupled_modes"


def test_the_simulate_package_gives_the_scenario_tables():
    from pedsense.simulate import (
        AmbientConfig,
        BridgeConfig,
        JumpingConfig,
        NoiseConfig,
        Scenario,
        SimulationConfig,
        StandingConfig,
        WalkingConfig,
    )

    s = Scenario(bridge=BridgeConfig(length_m=30.0), ambient=AmbientConfig(seed=3),
                 noise=NoiseConfig(level=0.02), simulation=SimulationConfig(duration_s=5.0),
                 pedestrians=[StandingConfig(activity="standing", position_m=10.0),
                              JumpingConfig(activity="jumping"),
                              WalkingConfig(activity="walking", gait="slow")])
    assert s == Scenario.from_dict(s.to_dict())
    assert s.bridge.build().length_m == 30.0


def test_scenario_docstring_names_from_dict_and_its_one_line_error():
    from pedsense.errors import InputError
    from pedsense.simulate import Scenario

    assert "from_dict" in Scenario.__doc__ and Scenario.from_dict.__doc__
    with pytest.raises(InputError, match=r"^scenario: pedestrians\[0\]\.mass: unknown key; did you mean mass_kg\?$"):
        Scenario.from_dict({"simulation": {"duration_s": 22.0},
                            "pedestrians": [{"activity": "standing", "mass": 60}]})


def test_the_crowd_package_gives_status_ingest_and_save_lazily():
    import pedsense.crowd as crowd
    from pedsense.crowd import bridge_status, ingest_paths, save_tracking
    from pedsense.crowd.pipeline import ingest_paths as ingest_defined
    from pedsense.crowd.status import bridge_status as status_defined
    from pedsense.crowd.status import save_tracking as save_defined

    assert (bridge_status, ingest_paths, save_tracking) == (status_defined, ingest_defined,
                                                            save_defined)
    assert {"bridge_status", "ingest_paths", "save_tracking"} <= set(crowd.__all__)
    # still lazy: importing the package loads neither the store side nor identification
    code = ("import sys, pedsense.crowd; print(sorted(m for m in ('pedsense.crowd.status', "
            "'pedsense.crowd.pipeline', 'pedsense.crowd.aggregate') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_modal_basis_repr_is_one_line_with_frequencies():
    from pedsense.model import Footbridge

    text = repr(Footbridge().modes)
    assert text == "ModalBasis(20 modes, 22 DOFs, frequencies_hz=[3.592, 14.37, 32.34, 57.56, ...])"
