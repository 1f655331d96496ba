"""pedsense identify: JSON contract, table, plot, and bad input (exit 2, one line).

Real data: Oxford step-counter DataSet (Oxford-step-counter/DataSet on GitHub), CC BY 4.0.
"""

import json
import re

import numpy as np
import pytest
from sigfixtures import damped_modes, time_axis

from pedsense.recordings.pedsense_csv import write_pedsense_csv


def _csv(tmp_path, n_cols=1):
    t = time_axis(22.0)
    rng = np.random.default_rng(0)
    cols = [damped_modes(t, [(3.57, 0.01, 0.0), (14.32, 0.002, 0.0)]) + 2e-4 * rng.standard_normal(t.size)
            for _ in range(n_cols)]
    path = tmp_path / "rec.csv"
    write_pedsense_csv(path, t, cols)
    return path


def test_json_output(run_cli, tmp_path):
    r = run_cli("identify", _csv(tmp_path), "--json")
    assert r.code == 0, r.err
    d = json.loads(r.out)
    assert abs(d["bridge_frequencies_hz"][0] - 3.57) < 0.005
    assert d["pacing_hz"] is None
    assert {"frequency_hz", "amplitude", "snr", "label", "uncertainty_hz"} <= set(d["peaks"][0])


def test_table_and_plot(run_cli, tmp_path):
    png = tmp_path / "out" / "spec.png"
    r = run_cli("identify", _csv(tmp_path), "--activity", "standing", "--plot", png)
    assert r.code == 0, r.err
    assert "bridge" in r.out and re.search(r"3\.5[67]\d\d", r.out), r.out
    assert png.exists() and png.stat().st_size > 10_000


def test_band_above_nyquist_is_one_line_exit_2(run_cli, tmp_path):
    r = run_cli("identify", _csv(tmp_path), "--band", "1", "80")
    assert r.code == 2
    assert r.err.strip().count("\n") == 0 and "Nyquist" in r.err


def test_bad_inputs_exit_2(run_cli, tmp_path):
    from clihelpers import one_line_error

    missing = tmp_path / "missing.csv"
    one_line_error(run_cli("identify", missing), f"{missing}: no such file or folder")
    bad = tmp_path / "bad.csv"
    bad.write_text("hello,world\n1,2\n")
    one_line_error(run_cli("identify", bad), f"{bad}: time column does not advance")
    one_line_error(run_cli("identify", _csv(tmp_path), "--activity", "dancing"),
                   "--activity must be standing, jumping, walking or deck, got 'dancing'")
    r = run_cli("identify", _csv(tmp_path, 2))
    one_line_error(r, "several pedestrian columns", "--column")
    r = run_cli("identify", _csv(tmp_path, 2), "--column", "pedestrian_2_acceleration_mps2", "--json")
    assert r.code == 0, r.err
    # the chosen column is analysed: both columns hold the same two modes
    assert abs(json.loads(r.out)["bridge_frequencies_hz"][0] - 3.57) < 0.005


def test_body_filter_flag_reaches_the_fit(run_cli, tmp_path):
    """A walker's damped mode 1 (6.5 Hz, well above the 2.7 Hz walking body) is fitted
    through the body's |H|^2 by default, which moves it up; --no-body-filter fits the
    plain model."""
    from pedsense.simulate import Scenario, simulate

    sim = simulate(Scenario.from_dict({
        "bridge": {"length_m": 33.0, "flexural_rigidity_Nm2": 4.55e9, "mass_per_length_kgm": 224.0,
                   "elements": 10, "damping_ratio": 0.018},
        "ambient": {"force_std_N": 5.0, "seed": 4}, "noise": {"level": 0.0, "seed": 1},
        "simulation": {"sample_rate_hz": 100.0},
        "pedestrians": [{"activity": "walking", "mass_kg": 75.0, "gait": "normal"}],
    }))
    path = tmp_path / "walk.csv"
    write_pedsense_csv(path, sim.time_s, [sim.pedestrian_acceleration_mps2[0]])
    out = {}
    for flag in ("--body-filter", "--no-body-filter"):
        r = run_cli("identify", path, "--json", flag)
        assert r.code == 0, r.err
        d = json.loads(r.out)
        assert d["pacing_hz"] == pytest.approx(2.0, abs=0.01)  # the normal gait's pacing
        out[flag] = [m["frequency_hz"] for m in d["modes"] if 6.2 < m["frequency_hz"] < 6.8]
    on, off = out["--body-filter"], out["--no-body-filter"]
    assert on and off
    # measured: 6.508 Hz with the filter, 6.488 Hz without (FE: 6.501 Hz)
    assert on[0] > off[0] + 0.01


def test_plot_format_is_checked_before_any_work(run_cli, tmp_path):
    for bad in ("spec.txt", "spec"):
        r = run_cli("identify", _csv(tmp_path), "--plot", tmp_path / bad)
        assert r.code == 2 and r.err.strip().count("\n") == 0, r.err
        assert "image format" in r.err
        assert not (tmp_path / bad).exists()
    r = run_cli("inspect", _csv(tmp_path), "--plot", tmp_path / "x.xyz")
    assert r.code == 2 and r.err.strip().count("\n") == 0, r.err
    assert "unsupported image format '.xyz'" in r.err and not (tmp_path / "x.xyz").exists()


def test_no_metadata_ignores_the_sidecar_hints(run_cli, tmp_path):
    """A pedsense CSV's sidecar carries the simulation's hints; --no-metadata runs blind."""
    path = _csv(tmp_path)
    sidecar = path.with_suffix(".json")
    # the shape `pedsense simulate` writes
    sidecar.write_text(json.dumps({
        "bridge": {"length_m": 33.0, "mass_per_length_kgm": 224.0},
        "pedestrians": [{"activity": "standing", "pedestrian_mass_kg": 60.0, "position_m": 9.9}]}))
    hinted = json.loads(run_cli("identify", path, "--json").out)
    blind = json.loads(run_cli("identify", path, "--json", "--no-metadata").out)
    assert hinted.get("empty_bridge_frequencies_hz")
    assert not blind.get("empty_bridge_frequencies_hz")
    # the hints are the sidecar's: 60 kg standing at 9.9 m on the 224 kg/m, 33 m span raise
    # the identified f_b1 by 3.5916 / 3.568 (GUIDE section 4), as in test_identify.py
    ratio = hinted["empty_bridge_frequencies_hz"][0] / hinted["bridge_frequencies_hz"][0]
    assert ratio == pytest.approx(3.5916 / 3.568, rel=1e-3)
    assert blind["bridge_frequencies_hz"] == hinted["bridge_frequencies_hz"]


def test_table_lists_mode_estimates_with_uncertainty(run_cli, tmp_path):
    r = run_cli("identify", _csv(tmp_path))
    assert r.code == 0, r.err
    assert re.search(r"bridge frequencies \(Hz\): 3\.5\d+ ± 0\.\d+", r.out), r.out


def test_plot_marks_one_pacing_peak_per_harmonic_and_reaches_the_cited_peak(recordings_dir):
    """A real walk has dozens of weak pacing peaks around each line: the plot marks the
    strongest per harmonic. Its range reaches the strongest unlabelled peak, which the
    "no bridge mode" note cites (it stopped at 25 Hz while the band ran to 45 Hz)."""
    from pedsense.cli.identify import _marked_peaks, _plot_top_hz
    from pedsense.recordings import read_recording
    from pedsense.signal import identify

    rec = read_recording(recordings_dir / "oxford-step-counter" / "validation"
                         / "user1_hand_1506421989895.csv")
    r = identify(rec)
    pacing = [p for p in r.peaks if p.label == "pacing"]
    marked = [p for p in _marked_peaks(r) if p.label == "pacing"]
    ks = [p.harmonic for p in marked]
    assert len(pacing) > 2 * len(marked) and len(ks) == len(set(ks))
    for p in marked:
        assert p.amplitude == max(q.amplitude for q in pacing if q.harmonic == p.harmonic)
    free = [p for p in r.peaks if p.label == "unknown"]
    strongest = max(free, key=lambda p: p.snr).frequency_hz
    assert _plot_top_hz(r) >= min(strongest, r.band_hz[1])


def test_plot_shows_the_noise_floor_and_the_bridge_threshold():
    """The plot draws what the peaks were judged against: the running-median floor of the
    analysed spectrum and that floor raised by the bridge threshold. The peak identified as
    the bridge mode stands above the threshold curve, and the JSON states the threshold."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pedsense.cli.identify import identification_figure
    from pedsense.recordings.recording import Recording
    from pedsense.signal import identify

    t = time_axis(22.0)
    x = damped_modes(t, [(3.57, 0.01, 0.0), (14.32, 0.002, 0.0)])
    x = x + 2e-4 * np.random.default_rng(0).standard_normal(t.size)
    r = identify(Recording(t, x, 100.0), activity="standing")
    assert r.bridge_threshold_db == pytest.approx(12.0)
    assert r.to_dict()["bridge_threshold_db"] == pytest.approx(12.0)
    assert r.noise_floor.shape == r.spectrum.amplitude.shape
    fig = identification_figure(r, "test")
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    plt.close(fig)
    thr = lines["bridge threshold (floor + 12.0 dB)"]
    np.testing.assert_allclose(lines["noise floor (running median)"].get_ydata(), r.noise_floor)
    np.testing.assert_allclose(thr.get_ydata(), r.noise_floor * 10 ** 0.6)
    top = max((p for p in r.peaks if p.label == "bridge"), key=lambda p: p.amplitude)
    k = int(np.argmin(np.abs(r.spectrum.frequency_hz - top.frequency_hz)))
    assert top.amplitude > thr.get_ydata()[k]


def _k_set(text: str) -> set[int]:
    """``"1-3, 5, 7"`` as {1, 2, 3, 5, 7}."""
    out: set[int] = set()
    for part in text.split(","):
        a, _, b = part.strip().partition("-")
        out |= set(range(int(a), int(b or a) + 1))
    return out


def test_pacing_note_names_the_harmonics_the_table_labels(recordings_dir, run_cli):
    """The Samsung front-pocket walk's note said "harmonics seen: 1" while the table labelled
    harmonics 2-15 (an open-ended comb, blanked to 25 Hz). The note now gives the lines the
    comb was found from and the harmonics labelled, which are the table's. (Its pacing came
    from a stride comb until 2026-12-22; at 2.4 m/s2 RMS the walk's comb test now finds
    harmonics 1-8 of the same 1.594 Hz.)"""
    path = (recordings_dir / "oxford-step-counter" / "optimisation"
            / "Samsung_Carmelo_Hard_FrontPocket_1" / "accelerometer.csv")
    r = run_cli("identify", path, "--json")
    assert r.code == 0, r.err
    out = json.loads(r.out)
    note = next(n for n in out["notes"] if re.match(r"pacing \d", n))
    assert "found from harmonics 1, 2, 3" in note and "and stride lines at" in note, note
    assert out["pacing_hz"] == pytest.approx(1.594, abs=0.002)
    ks = {p["harmonic"] for p in out["peaks"] if p["label"] == "pacing"}
    m = re.search(r"harmonics k = ([\d, -]+?)(?: \(|;| and)", note)
    assert m is not None, note
    assert _k_set(m.group(1)) == {k for k in ks if k} and max(ks) >= 10
    assert ("stride lines (k = 0" in note) == (0 in ks)


def test_walkers_p_value_caveat_only_for_a_walkers_record(run_cli, tmp_path):
    """"weak modes in a walker's record are wrong more often" was printed under a standing
    record's modes too. The JSON says which activity was assumed."""
    from sigfixtures import walker

    stand = _csv(tmp_path)
    t = time_axis(22.0)
    x = walker(t, 1.9) + damped_modes(t, [(3.57, 0.01, 0.0)])
    x = x + 2e-4 * np.random.default_rng(1).standard_normal(t.size)
    walk = tmp_path / "walk.csv"
    write_pedsense_csv(walk, t, [x])
    caveat = "weak modes in a walker's record"
    for args, walker_record in [((stand, "--activity", "standing"), False), ((stand,), False),
                                ((stand, "--activity", "deck"), False),
                                ((walk, "--activity", "walking"), True), ((walk,), True)]:
        r = run_cli("identify", *args)
        assert r.code == 0, r.err
        text = " ".join(r.out.split())
        assert "noise p-value" in text
        assert (caveat in text) == walker_record, (args, text)
        assert ("necessary for trust, not sufficient" in text) != walker_record
    d = json.loads(run_cli("identify", stand, "--activity", "Standing", "--json").out)
    assert d["activity"] == "standing"
    assert json.loads(run_cli("identify", walk, "--json").out)["activity"] is None


def test_plot_puts_the_mode_labels_above_the_curve_and_apart():
    """The bridge frequencies' labels stood inside the axes, over the curve's own peaks (the
    3.574 and 14.366 labels of a walk were hard to read). They now stand above the frame,
    below the title, and two modes 0.1 Hz apart get labels that do not touch."""
    from dataclasses import replace

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pedsense.cli.identify import identification_figure
    from pedsense.recordings.recording import Recording
    from pedsense.signal import identify

    t = time_axis(22.0)
    x = damped_modes(t, [(3.57, 0.01, 0.0), (14.32, 0.002, 0.0)])
    r = identify(Recording(t, x + 2e-4 * np.random.default_rng(0).standard_normal(t.size), 100.0))
    r = replace(r, bridge_frequencies_hz=(3.57, 14.30, 14.40, 14.45))
    fig = identification_figure(r, "test")
    try:
        fig.canvas.draw()
        ax = fig.axes[0]
        frame = ax.get_window_extent()
        title = ax.title.get_window_extent()
        from matplotlib.text import Text

        # the text alone, not the leader an annotation draws to its line
        boxes = [Text.get_window_extent(a) for a in ax.texts if a.get_text() in
                 {f"{f:.3f}" for f in r.bridge_frequencies_hz}]
        assert len(boxes) == 4
        for b in boxes:
            assert b.y0 >= frame.y1 - 0.5 and b.y1 <= title.y0 + 0.5
            assert frame.x0 - 1 <= b.x0 and b.x1 <= frame.x1 + 1
        boxes.sort(key=lambda b: b.x0)
        assert all(a.x1 <= b.x0 for a, b in zip(boxes, boxes[1:], strict=False))
    finally:
        plt.close(fig)


def test_plot_creates_missing_folders_as_its_help_says(run_cli, tmp_path):
    """--plot a/b/x.png makes a/b (as every output path does); --help and the docs say so."""
    import typer

    from pedsense.cli import app

    png = tmp_path / "a" / "b" / "x.png"
    r = run_cli("identify", _csv(tmp_path), "--plot", png)
    assert r.code == 0, r.err
    assert png.is_file()
    cmd = typer.main.get_command(app).commands["identify"]
    plot_help = next(p.help for p in cmd.params if "--plot" in getattr(p, "opts", ()))
    assert "folders missing on its path are created" in plot_help


def test_uncertainties_are_printed_with_two_significant_digits():
    """A 20-minute record's 3e-5 Hz uncertainty was printed as '3.5700 ± 0.0000'."""
    from pedsense.cli.identify import _with_uncertainty

    assert _with_uncertainty(3.57, 3.2e-5) == "3.570000 ± 0.000032"
    assert _with_uncertainty(3.5, 9.9e-4) == "3.50000 ± 0.00099"
    assert _with_uncertainty(3.5919, 0.0123) == "3.5919 ± 0.0123"  # at least 4 decimals
    assert _with_uncertainty(3.5, 0.0) == "3.5000 ± 0.0000"
