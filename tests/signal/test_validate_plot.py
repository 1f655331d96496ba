"""``pedsense validate --plot``: the f_b1 error histograms (one record's and a crowd's)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from clihelpers import one_line_error
from pedsense.cli.validate import (
    CROWD_PLOT_CLIP_PCT,
    PLOT_CLIP_PCT,
    crowd_validation_figure,
    validation_figure,
)
from pedsense.signal.validate import CaseResult, summarize

PNG = b"\x89PNG\r\n\x1a\n"


def _case(i: int, activity: str, blind_pct: float | None, hinted_pct: float | None,
          shift_pct: float = -0.5) -> CaseResult:
    f = 4.0
    return CaseResult(case=i, activity=activity, params={}, true_f1_hz=f, true_f2_hz=4 * f,
                      coupled_f1_hz=f * (1 + shift_pct / 100),
                      blind_f1_hz=None if blind_pct is None else f * (1 + blind_pct / 100),
                      hinted_f1_hz=None if hinted_pct is None else f * (1 + hinted_pct / 100),
                      f2_considered=False, f2_hit=False, blind_pacing_hz=None,
                      coupled_damping_ratio=0.01, duration_s=22.0)


def _stairs(ax, label: str):
    (p,) = [p for p in ax.patches if p.get_label() == label]
    return p.get_data()


def _bars(ax, label: str) -> np.ndarray:
    return np.asarray(_stairs(ax, label).values)


def test_histograms_count_every_case_and_clip_the_far_ones():
    rs = [_case(0, "standing", -0.5, 0.1), _case(1, "standing", 7.0, 0.2),
          _case(2, "standing", None, -9.0), _case(3, "jumping", -0.3, 0.0),
          _case(4, "walking", 0.4, None)]
    fig = validation_figure(rs, summarize(rs), "t")
    st, ju, wa = fig.axes[:3]
    assert [a.get_title() for a in (st, ju, wa)] == ["standing", "jumping", "walking"]
    blind, hinted = _bars(st, "blind"), _bars(st, "hinted")
    assert blind.sum() == 2 and hinted.sum() == 3          # None (no f_b1) is not drawn
    assert blind[-1] == 1 and hinted[0] == 1               # +7 % and -9 % in the outer bins
    text = st.texts[0].get_text()
    assert "beyond ±5 %: blind 1, hinted 1" in text and "no f_b1 found: blind 1, hinted 0" in text
    # the added-mass shift is the coupled frequency's: -0.5 % for each of the three
    shift = _stairs(st, "added-mass shift (coupled f_b1)")
    k = int(np.argmax(shift.values))
    assert shift.values.sum() == 3 and shift.edges[k] <= -0.5 <= shift.edges[k + 1]
    assert _bars(wa, "blind").sum() == 1 and _bars(wa, "hinted").sum() == 0
    assert st.get_xlim()[1] > PLOT_CLIP_PCT


def test_crowd_histogram_uses_the_tolerance_and_counts_misses():
    out = {"tolerance_pct": 0.5, "summary": {"f1_success": 0.5, "f1_oracle_success": 1.0},
           "results": [{"f1_error_pct": 0.1, "oracle_f1_error_pct": 0.05},
                       {"f1_error_pct": -4.0, "oracle_f1_error_pct": 0.2},
                       {"f1_error_pct": None, "oracle_f1_error_pct": None}]}
    fig = crowd_validation_figure(out, "crowd")
    ax = fig.axes[0]
    cons = _bars(ax, "consensus (lowest mode)")
    assert cons.sum() == 2 and cons[0] == 1                # -4 % clipped to the first bin
    assert _bars(ax, "oracle (added masses known)").sum() == 2
    text = ax.texts[0].get_text()
    assert f"beyond ±{CROWD_PLOT_CLIP_PCT:g} %: 1 (oracle 0)" in text and "no mode: 1" in text
    (span,) = [p for p in ax.patches if p.get_label().startswith("success")]
    lo, hi = span.get_x(), span.get_x() + span.get_width()
    assert (lo, hi) == (pytest.approx(-0.5), pytest.approx(0.5))


def test_validate_plot_writes_an_image_and_keeps_json(run_cli, tmp_path):
    out = tmp_path / "sub" / "errors.png"
    r = run_cli("validate", "--cases", "3", "--seed", "1", "--workers", "1", "--json",
                "--plot", str(out))
    assert r.code == 0, r.err
    assert out.read_bytes()[:8] == PNG
    assert json.loads(r.out)["cases"] == 3


def test_validate_crowd_plot_writes_an_image(run_cli, tmp_path):
    out = tmp_path / "crowd.svg"
    r = run_cli("validate", "--crowd", "--crossings", "3", "--cases", "2", "--seed", "5",
                "--workers", "1", "--plot", str(out))
    assert r.code == 0, r.err
    assert out.read_text(encoding="utf-8").lstrip().startswith("<?xml")


def test_validate_plot_bad_format_refused_before_any_work(run_cli, tmp_path):
    out = tmp_path / "errors.txt"
    r = run_cli("validate", "--cases", "100000", "--plot", str(out))
    one_line_error(r, "unsupported image format")
    assert not out.exists()
