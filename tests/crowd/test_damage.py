"""Damage demonstration: a 10 % EI loss over one element is flagged, an unchanged bridge is not."""

from __future__ import annotations

import pytest

from pedsense.crowd.demo import damage_demonstration

from .conftest import FAST


@pytest.mark.slow
def test_ten_percent_stiffness_loss_is_flagged_and_the_control_is_not():
    r = damage_demonstration(crossings_per_window=40, baseline_windows=3, after_windows=1,
                             element=4, loss_fraction=0.10, seed=0, workers=2,
                             identify_options=FAST)
    # the FE model says what to expect: f_b1 drops ~1.06 %, f_b2 only ~0.13 %
    assert r["fe_shift_pct"][0] == pytest.approx(-1.059, abs=0.01)
    assert r["fe_shift_pct"][1] == pytest.approx(-0.133, abs=0.01)
    assert r["crossings_after_change"] == 40
    # unchanged bridge, same number of crossings: no flag at all
    assert r["control_flags"] == 0, r["control"]["flags"]
    # damaged bridge: mode 1 flagged in the first window after the change
    f = r["f1_flag"]
    assert f is not None, r["damaged"]["windows"][-1]
    assert f["shift_pct"] < -0.5
    assert f["frequency_hz"] < f["band_hz"][0]
    assert f["support"] >= 5 and len(f["recording_ids"]) == f["support"]
    # the crowd's measured shift is close to the FE shift
    assert r["measured_f1_shift_pct"][0] == pytest.approx(r["fe_shift_pct"][0], abs=0.5)
