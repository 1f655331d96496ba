"""Figure studies: files are written and the findings match the paper's qualitative statements.

Every assertion is on numbers computed from the simulated data (``findings``),
not on the study's own pass/fail verdicts.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pedsense.studies.common import StudyResult
from pedsense.studies.registry import run_study

_CACHE: dict[str, StudyResult] = {}


@pytest.fixture(scope="module")
def outdir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("reproduce")


def study(name: str, outdir: Path) -> StudyResult:
    if name not in _CACHE:
        _CACHE[name] = run_study(name, outdir, seed=0)
    return _CACHE[name]


@pytest.mark.parametrize("name", ["fig4", "fig5", "fig7", "fig8", "fig9", "fig11", "fig12", "fig13",
                                  "fig14", "fig15", "fig16", "fig17", "fig18", "fig19"])
def test_study_writes_png_data_and_json(name, outdir):
    r = study(name, outdir)
    pngs = [p for p in r.files if p.suffix == ".png"]
    assert pngs and all(p.stat().st_size > 10_000 for p in pngs)
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    csvs = [p for p in r.files if p.suffix == ".csv"]
    assert csvs
    for p in csvs:
        df = pd.read_csv(p)
        assert len(df) > 10 and df.select_dtypes("number").notna().all().all()
    js = json.loads((outdir / f"{name}.json").read_text())
    assert js["name"] == name and js["paper_statement"] and js["checks"]
    assert not list(outdir.glob(".*.tmp*"))  # no temporary leftovers


def test_fig4_low_pass_and_no_pedestrian_peak(outdir):
    f = study("fig4", outdir).findings
    ratio = f["pedestrian_over_bridge_ratio"]
    assert ratio[0] > 1.0 and ratio[1] < 1.0 and ratio[2] < 1.0
    assert f["pedestrian_prominence_at_own_frequency_db"] < 6.0
    assert min(f["pedestrian_snr_at_modes_db"]) > 10.0


def test_fig5_pedestrian_peak_emerges_as_damping_drops(outdir):
    f = study("fig5", outdir).findings
    prom = f["prominence_at_fps_db"]
    assert f["damping_ratio_scale"][0] == 1.0
    assert prom[0] < 6.0 and prom[-1] > prom[0] + 10.0
    assert f["change_at_fb1_db"] < 0.5 * f["change_at_fps_db"]


def test_fig8_jump_boosts_fb1_only(outdir):
    g = study("fig8", outdir).findings["jumping_over_standing"]
    assert g[0] > 3.0
    assert all(1 / 1.5 < x < 1.5 for x in g[1:])


def test_fig9_mode2_absent_at_its_node(outdir):
    f = study("fig9", outdir).findings
    amp = f["pedestrian_amplitude_mps2"]
    assert amp["16.5"][1] < 0.1 * amp["6.6"][1]
    fb1 = [amp[k][0] for k in ("3.3", "6.6", "13.2", "16.5")]
    assert np.all(np.diff(fb1) > 0)


def test_fig11_force_lines_at_pacing_harmonics(outdir):
    top = study("fig11", outdir).findings["top3_peaks_hz"]
    assert np.allclose(top, [2.0, 4.0, 6.0], atol=1 / 22)


def test_fig12_excitation_peaks_when_walker_at_node(outdir):
    f = study("fig12", outdir).findings
    assert abs(f["peak_time_s"] - 6.6) <= 0.5
    # outside 4.4-8.8 s the walker is off the node's two elements: only the ambient force is
    # left, so its largest value there cannot exceed the ambient's (measured: equal, 3.36 N)
    assert f["max_abs_outside_4p4_8p8_s_N"] <= f["max_abs_ambient_N"]
    assert f["max_abs_outside_4p4_8p8_s_N"] == pytest.approx(f["max_abs_ambient_N"], rel=0.5)
    assert f["peak_N"] < f["jumping_force_peak_N"]


def test_fig13_camel_humps_at_modes_2_and_3(outdir):
    # Yang, Lin & Yau (GUIDE.md section 4): mode n seen from a sensor crossing at v is split to
    # f_n -+ n v / (2 L); the paper's walker: v = 1.5 m/s (Table 2, normal walk), L = 33 m, so
    # 1/22 Hz at n = 2 (one resolution bin of the 22 s crossing) and 1.5/22 Hz at n = 3.
    speed, span = 1.5, 33.0
    # The humps are read on an 8x zero-padded spectrum: each hump's maximum sits on a grid of
    # (1/22)/8 Hz, and the Hann window's overlap of the two humps pulls them by a fraction of
    # that; one padded bin, 1/176 Hz, is what that resolution allows for the half split
    # (measured: +0.0028 Hz at n = 2, 0 at n = 3). The old tolerance, 1/22 Hz, was the whole
    # mode-2 half split.
    padded_bin = 1 / 22 / 8
    f = study("fig13", outdir).findings
    for n in (2, 3):
        h = f["humps"][n]
        theory = n * speed / (2 * span)
        assert h is not None and h["straddles_mode"]
        assert h["trough_amplitude"] < min(h["left_amplitude"], h["right_amplitude"])
        assert h["theory_half_split_hz"] == pytest.approx(theory, rel=1e-9)
        assert h["half_split_hz"] == pytest.approx(theory, abs=padded_bin)
    assert min(f["pedestrian_amplitude_at_pacing_mps2"]) > max(f["pedestrian_amplitude_at_modes_mps2"][1:])


def test_fig15_slow_walk_masks_fb1_and_resolution_coarsens(outdir):
    f = study("fig15", outdir).findings
    slow = f["slow"]
    assert abs(slow["strongest_peak_3_to_4hz"] - 3.4) <= slow["resolution_hz"]
    res = [f[g]["resolution_hz"] for g in ("slow", "normal", "fast", "jog")]
    assert np.all(np.diff(res) > 0)
    splits = [f[g]["hump_mode2"]["half_split_hz"] for g in ("slow", "normal", "fast", "jog")]
    assert np.all(np.diff(splits) > 0)


def test_fig17_noise_adds_floor_not_bridge_amplitude(outdir):
    f = study("fig17", outdir).findings
    for act, ratios in f["amplitude_ratio_20pct_over_clean"].items():
        assert 0.8 < ratios[0] < 1.2, act
    snr = f["snr_db"]["standing"]
    assert snr["0.2"][2] < snr["0"][2]  # f_b3 loses SNR with noise
    assert not f["blind_found"]["jumping"]["0.2"][2]


def test_fig18_cases_match_paper_frequencies(outdir):
    cases = study("fig18", outdir).findings["cases"]
    for c in cases.values():
        assert np.allclose(c["fe_hz"], c["paper_hz"], rtol=5e-4)
    assert cases["1"]["above_nyquist"] == [False, False, True]
    amp3 = cases["3"]["amplitude_pacing_mps2"]
    assert amp3[0] > amp3[1]


def test_fig19_damping_lowers_bridge_peaks_not_pacing(outdir):
    f = study("fig19", outdir).findings["amplitudes_mps2"]
    for act in ("standing", "jumping"):
        for n in range(3):
            a = [f[act][k][n] for k in ("0.01", "0.02", "0.05")]
            assert np.all(np.diff(a) < 0), (act, n, a)
    p1, p5 = f["walking"]["0.01"][3:], f["walking"]["0.05"][3:]
    assert all(0.75 < b / a < 1.25 for a, b in zip(p1, p5, strict=True))


def test_fig18_case4_higher_modes_judged_like_cases_1_to_3(outdir):
    """The paper reads "the higher footbridge frequencies can still be identified" off its plot,
    knowing where they are, as for cases 1-3 ("visible"); only f_b1 is about telling the mode
    from the pacing line without that knowledge. The case-4 check once asked blind
    identification for f_b2/f_b3 (8.0 and 18.0 Hz = 4 and 9 x 2 Hz, which pedsense blanks as
    pacing multiples) and so differed although both modes stand > 25 dB over their floor."""
    r = study("fig18", outdir)
    c4 = r.findings["cases"]["4"]
    assert c4["visible"][1] and c4["visible"][2]
    assert min(c4["snr_db"][1:]) > 20.0
    expected = c4["visible"][1] and c4["visible"][2] and c4["blind_identified_hz"][0] is None
    (check,) = [c for c in r.checks if c.statement.startswith("case 4: f_b2 and f_b3")]
    assert check.passed == expected


def test_fig19_mode3_damping_is_rayleighs_and_its_visibility_is_measured_outside_its_band(outdir):
    f = study("fig19", outdir).findings
    # Rayleigh on modes 1-2 (omega_2 = 4 omega_1, omega_3 = 9 omega_1 for the SS beam):
    # xi_3 / xi = 4/45 + 9/5 = 1.889; the standing body adds ~0.02 %
    assert 1.85 < f["mode_damping_ratios"]["standing"]["0.01"][2] / 0.01 < 1.95
    # measured outside its own half-power band, the broad f_b3 bump at xi = 1 % reads a few dB
    # short of 13.5 dB (an isolated noise-free mode of that width), not ~1 dB (its own skirt)
    assert 5.0 < f["snr_db"]["standing"]["0.01"][2] < 13.5
    # what carries the walker's f_b1 at xi = 5 %: the ambient force (it falls > 30x without it)
    assert f["walking_fb1_amplitude_without_ambient_at_5pct_mps2"] < f["amplitudes_mps2"]["walking"]["0.05"][0] / 30


def test_fig14_body_transmissibility_does_not_depend_on_mass(outdir):
    """Eq. (1) scales m, c, k with M_p: the body's transmissibility |T(f)| is mass-free, while
    the damping it adds to a mode grows with mass (the f_b3 trend's explanation)."""
    f = study("fig14", outdir).findings
    t = f["pedestrian_over_bridge_ratio"]["standing_9.9m"]
    for n in range(3):
        v = [t[k][n] for k in ("40", "60", "80", "100")]
        assert max(v) / min(v) < 1.02, (n, v)
    # closed form at 32.34 Hz: |k + i c w| / |k - m w^2 + i c w| per kg = 0.249
    w = 2 * np.pi * 32.34
    closed = abs(1340 + 51.6j * w) / abs(1340 - 1.03 * w**2 + 51.6j * w)
    assert abs(t["60"][2] - closed) < 0.01
    z = [f["coupled_damping_ratios"]["standing_9.9m"][k][2] for k in ("40", "60", "80", "100")]
    assert np.all(np.diff(z) > 0)


def test_report_is_written_last_and_links_exist(tmp_path):
    from pedsense.studies.report import reproduce_all

    summary = reproduce_all(tmp_path, names=["fig11", "fig12"])
    md = (tmp_path / "report.md").read_text()
    html = (tmp_path / "report.html").read_text()
    assert "![fig11](fig11.png)" in md and "fig12.png" in md
    assert "data:image/png;base64," in html
    assert [s["name"] for s in summary["studies"]] == ["fig11", "fig12"]
    # the counts the CLI prints are the checks' own verdicts
    verdicts = [c["verdict"] for s in summary["studies"] for c in s["checks"]]
    assert summary["checks"] == {"agree": verdicts.count("agrees"),
                                 "checks": len(verdicts) - verdicts.count("note"),
                                 "notes": verdicts.count("note")}
    assert summary["checks"]["checks"] >= 1
    newest_study_file = max(p.stat().st_mtime_ns for p in tmp_path.glob("fig1*"))
    assert (tmp_path / "report.md").stat().st_mtime_ns >= newest_study_file
