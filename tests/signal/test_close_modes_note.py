"""A walker's record that lists one mode twice gets a note (both estimates stay reported)."""

import numpy as np

from pedsense.signal import identify
from pedsense.signal.identify import CLOSE_MODES_REL
from pedsense.simulate import Scenario, simulate


def _walk(i: int):
    # the 200 simulated walks over the paper's bridge the rule was measured on (seeded draws)
    rng = np.random.default_rng([7, i])
    d = {"ambient": {"force_std_N": 1.0, "seed": int(rng.integers(1e9))},
         "noise": {"level": float(rng.uniform(0, 0.1)), "seed": int(rng.integers(1e9))},
         "bridge": {"damping_ratio": float(rng.uniform(0, 0.02))},
         "pedestrians": [{"activity": "walking", "mass_kg": float(rng.uniform(45, 100)),
                          "gait": ["slow", "normal", "fast"][i % 3]}]}
    return simulate(Scenario.from_dict(d))


def test_mode_two_listed_twice_gets_the_note():
    sim = _walk(81)
    fe = np.asarray(sim.truth["bridge_frequencies_hz"])
    ident = identify(sim.recording(0), use_metadata=False)
    f = ident.bridge_frequencies_hz
    close = [(a, b) for a, b in zip(f[:-1], f[1:], strict=True) if b <= a * (1 + CLOSE_MODES_REL)]
    assert len(close) == 1
    lo, hi = close[0]
    assert abs(lo / fe[1] - 1) < 0.03 and abs(hi / fe[1] - 1) < 0.03   # both are FE mode 2
    (note,) = [n for n in ident.notes if "one mode can show twice" in n]
    assert f"{lo:.3f} and {hi:.3f} Hz" in note


def test_no_note_where_the_modes_are_apart():
    sim = _walk(1)
    ident = identify(sim.recording(0), use_metadata=False)
    f = np.asarray(ident.bridge_frequencies_hz)
    assert f.size >= 2 and np.all(f[1:] / f[:-1] > 1 + CLOSE_MODES_REL)
    assert not any("one mode can show twice" in n for n in ident.notes)
