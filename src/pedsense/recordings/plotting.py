"""Figures for ``pedsense inspect --plot``: spectrogram and spectrum of a recording.

matplotlib is imported inside the function, so importing this module is cheap.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from pedsense.recordings.motion import STILL_RMS_MPS2, STILL_WINDOW_S, motion_summary, window_rms
from pedsense.recordings.recording import Recording

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Label of the spectrogram's colour bar: 10 log10 of scipy's one-sided PSD of the vertical
#: acceleration in m/s^2, so decibels relative to 1 (m/s^2)^2/Hz.
SPECTROGRAM_COLORBAR_LABEL = "PSD (dB re 1 (m/s²)²/Hz)"
#: The frequency axes stop here by default (or at the Nyquist frequency if lower): identify's
#: default band is 1-45 Hz. The panels' titles say where they stop.
PLOT_MAX_HZ = 50.0
#: Length of the spectrogram's segments (s; the whole record if shorter).
SPECTROGRAM_SEGMENT_S = 8.0


def inspection_figure(recording: Recording, max_frequency_hz: float | None = None) -> Figure:
    """A three-panel figure (1 s RMS, spectrogram over time, Welch spectrum) of the longest segment.

    The caller saves and closes it (``pedsense inspect --plot`` uses
    :func:`pedsense.cli._files.write_figure`). The frequency axes stop at
    ``max_frequency_hz`` (default: the raw sensor's Nyquist frequency, capped at
    :data:`PLOT_MAX_HZ`), and the panels' titles say so (with the Nyquist frequency when
    they stop below it).

    On top, the 1 s RMS over time with the "moving" level of :mod:`pedsense.recordings.motion`
    and the longest still part shaded (what ``identify --activity standing`` analyses, and
    what ``--window`` may choose instead).

    The spectrogram is scipy's one-sided power spectral density (``scaling="density"``) of
    the vertical acceleration (mean removed, m/s^2) in 8 s segments (the whole record if
    shorter) overlapping by 3/4, shown as 10 log10 of it: its colour bar reads dB re
    1 (m/s²)²/Hz, the same quantity as the Welch spectrum below it, on a log scale. Each
    column is drawn at its segment's centre, one step (2 s) wide, so the first and last
    3 s (half a segment less half a step; more at the end when the samples after the last
    segment do not fill a step) have no column: they are hatched, and the title says so.
    On a simulated walker's or jumper's record the shaded span is labelled "no movement"
    (:func:`pedsense.recordings.inspect.simulated_motion_note`).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from scipy import signal

    from pedsense.recordings.inspect import simulated_motion_note

    seg = recording.longest_segment()
    fs = seg.sample_rate_hz
    a = seg.acceleration_mps2 - seg.acceleration_mps2.mean()
    raw = float(recording.metadata.get("raw_sample_rate_hz", fs))
    nyquist = raw / 2.0
    fmax = max_frequency_hz if max_frequency_hz is not None else min(nyquist, PLOT_MAX_HZ)
    nper = int(min(a.size, max(16, round(SPECTROGRAM_SEGMENT_S * fs))))
    nover = nper * 3 // 4
    f, tt, sxx = signal.spectrogram(a, fs=fs, nperseg=nper, noverlap=nover,
                                    scaling="density", mode="psd")
    fw, pw = signal.welch(a, fs=fs, nperseg=int(min(a.size, max(16, round(20 * fs)))))
    fig, (ax0, ax1, ax2) = plt.subplots(3, 1, figsize=(8, 8.5), constrained_layout=True,
                                        gridspec_kw={"height_ratios": [1, 2.2, 2.2]})
    # where the phone moved (1 s RMS) and the longest still part: what --window may choose
    with np.errstate(over="ignore", invalid="ignore"):
        starts, rms = window_rms(seg)
        still = motion_summary(seg).still
    if rms.size:
        ax0.semilogy(starts + 0.5 * STILL_WINDOW_S, np.maximum(rms, 1e-6), lw=0.9, color="0.2",
                     label="1 s RMS")
    ax0.axhline(STILL_RMS_MPS2, color="tab:red", lw=0.8, ls="--",
                label=f"moving: {STILL_RMS_MPS2:g} m/s² or more")
    if still is not None:
        simulated = simulated_motion_note(recording) is not None
        label = (f"no movement {still[0]:.1f}–{still[1]:.1f} s (simulated: no gait motion)"
                 if simulated else f"longest still part {still[0]:.1f}–{still[1]:.1f} s")
        ax0.axvspan(still[0], still[1], color="tab:green", alpha=0.15, label=label)
    ax0.set_ylabel("RMS (m/s²)")
    ax0.legend(fontsize=7, loc="best")
    ax0.sharex(ax1)
    # cells: each column centred on its segment, one step wide (one segment: the whole record)
    t0 = float(seg.time_s[0])
    t_end = t0 + a.size / fs
    if tt.size > 1:
        step = (nper - nover) / fs
        t_edges = t0 + np.concatenate((tt - step / 2, [tt[-1] + step / 2]))
    else:  # one segment: drawn over the samples it holds
        t_edges = t0 + tt[0] + np.array([-0.5, 0.5]) * nper / fs
    m = f <= fmax
    fm = f[m]
    df = f[1] - f[0] if f.size > 1 else fs / 2
    f_edges = np.concatenate((fm - df / 2, [fm[-1] + df / 2])).clip(0.0, None)
    mesh = ax1.pcolormesh(t_edges, f_edges, 10 * np.log10(sxx[m] + 1e-20), shading="flat")
    fig.colorbar(mesh, ax=ax1, label=SPECTROGRAM_COLORBAR_LABEL)
    blank = [(lo, hi) for lo, hi in ((t0, t_edges[0]), (t_edges[-1], t_end)) if hi - lo > 1e-9]
    for k, (lo, hi) in enumerate(blank):
        ax1.axvspan(lo, hi, facecolor="none", edgecolor="0.5", hatch="//", lw=0,
                    label="_nolegend_" if k else "no segment centred here")
    ax1.set_xlim(t0, t_end)
    ax1.set_ylim(0.0, fmax)
    ax1.set_ylabel("frequency (Hz)")
    ax1.set_xlabel("time (s)")
    ax1.set_title(spectrogram_title(nper / fs, (nper - nover) / fs, tt.size,
                                    (t_edges[0] - t0, t_end - t_edges[-1]), fmax, nyquist),
                  fontsize=8)
    if blank:
        ax1.legend(fontsize=7, loc="upper right")
    ax0.set_title(
        f"{recording.provenance.get('source', '')}\n{recording.metadata.get('vertical_method', '')}",
        fontsize=8,
    )
    mw = fw <= fmax
    ax2.semilogy(fw[mw], pw[mw])
    ax2.set_xlim(0.0, fmax)
    ax2.set_xlabel("frequency (Hz)")
    ax2.set_ylabel("PSD ((m/s²)²/Hz)")
    ax2.set_title(f"Welch spectrum, {frequency_range_text(fmax, nyquist)}", fontsize=8)
    ax2.grid(True, which="both", alpha=0.3)
    return fig


def frequency_range_text(fmax_hz: float, nyquist_hz: float) -> str:
    """How far the frequency axes go: ``"0-50 Hz shown (the record is trusted up to 202.8 Hz)"``,
    or ``"0-50 Hz (the Nyquist frequency)"`` when that is all there is."""
    if fmax_hz < nyquist_hz * (1 - 1e-9):
        return (f"0–{fmax_hz:.4g} Hz shown (cut there; the record is trusted up to "
                f"{nyquist_hz:.4g} Hz)")
    return f"0–{nyquist_hz:.4g} Hz (the Nyquist frequency)"


def spectrogram_title(segment_s: float, step_s: float, n_columns: int,
                      blank_s: tuple[float, float], fmax_hz: float, nyquist_hz: float) -> str:
    """The spectrogram panel's title: segment length, where its columns are drawn, the
    blank ends (``blank_s``: seconds at the start and at the end with no column) and the
    frequency range (:func:`frequency_range_text`)."""
    first, last = (b if b > 1e-9 else 0.0 for b in blank_s)
    if n_columns > 1:
        where = (f"{segment_s:.3g} s segments every {step_s:.3g} s, each drawn at its centre "
                 f"±{step_s / 2:.3g} s")
    elif first or last:
        where = f"one {segment_s:.3g} s segment, drawn over its samples"
    else:
        where = f"one segment: the whole {segment_s:.3g} s"
    if first and abs(first - last) < 1e-6:
        where += f", so the first and last {first:.3g} s (hatched) have none"
    elif first or last:
        ends = " and ".join(t for t in (f"the first {first:.3g} s" if first else "",
                                        f"the last {last:.3g} s" if last else "") if t)
        where += f", so {ends} (hatched) {'have' if first and last else 'has'} none"
    return f"spectrogram: {where}\n{frequency_range_text(fmax_hz, nyquist_hz)}"
