"""A blind record with a gait comb whose lowest mode sits by a pacing line: the note that gives
the fixed-sensor reading (newcomer review: a standing record with a passer-by read 3.650 +-
0.025 Hz blind against a coupled 3.568 Hz, with no word that the reading hung on the comb)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pedsense.signal.identify import identify
from pedsense.simulate import Scenario, simulate

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "two-pedestrians.toml"
NOTE = "read as the walker's own record"


def _note(ident):
    return [n for n in ident.notes if n.startswith(NOTE)]


def test_standing_with_a_passer_by_gets_the_fixed_sensor_reading():
    sim = simulate(Scenario.from_toml(EXAMPLE))
    rec = sim.recording(0)  # the person standing at 9.9 m
    coupled = sim.truth["coupled_frequencies_hz"][0]
    blind = identify(rec, use_metadata=False)
    (note,) = _note(blind)
    told = identify(rec, use_metadata=False, activity="standing")
    # the blind value is off, the note's other reading is the one told "standing" gives
    assert abs(blind.bridge_frequencies_hz[0] / coupled - 1) > 0.015
    assert f"it reads {told.bridge_frequencies_hz[0]:.4f}" in note
    assert told.bridge_frequencies_hz[0] == pytest.approx(coupled, rel=0.01)
    # told, there is nothing to choose
    assert _note(told) == [] and _note(identify(rec, use_metadata=False, activity="walking")) == []
    # the modes themselves are as before: a note, not a change
    assert blind.bridge_frequencies_hz == identify(rec, use_metadata=False).bridge_frequencies_hz


def test_a_record_without_a_comb_gets_no_such_note():
    import tomllib

    d = tomllib.loads(EXAMPLE.read_text())
    d["pedestrians"] = d["pedestrians"][:1]  # the standing person alone
    d["simulation"]["duration_s"] = 22.0
    ident = identify(simulate(Scenario.from_dict(d)).recording(0), use_metadata=False)
    assert ident.pacing_hz is None and _note(ident) == []
