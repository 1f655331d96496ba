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


def inspection_figure(recording: Recording, max_frequency_hz: float | None = None) -> Figure:
    """A three-panel figure (1 s RMS, spectrogram over time, Welch spectrum) of the longest segment.

    The caller saves and closes it (``pedsense inspect --plot`` uses
    :func:`pedsense.cli._files.write_figure`). The frequency axes stop at
    ``max_frequency_hz`` (default: the raw sensor's Nyquist frequency, capped at 50 Hz).

    On top, the 1 s RMS over time with the "moving" level of :mod:`pedsense.recordings.motion`
    and the longest still part shaded (what ``identify --activity standing`` analyses, and
    what ``--window`` may choose instead).

    The spectrogram is scipy's one-sided power spectral density (``scaling="density"``) of
    the vertical acceleration (mean removed, m/s^2) in 8 s segments (the whole record if
    shorter) overlapping by 3/4, shown as 10 log10 of it: its colour bar reads dB re
    1 (m/s²)²/Hz, the same quantity as the Welch spectrum below it, on a log scale.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from scipy import signal

    seg = recording.longest_segment()
    fs = seg.sample_rate_hz
    a = seg.acceleration_mps2 - seg.acceleration_mps2.mean()
    raw = float(recording.metadata.get("raw_sample_rate_hz", fs))
    fmax = max_frequency_hz if max_frequency_hz is not None else min(raw / 2.0, 50.0)
    nper = int(min(a.size, max(16, round(8 * fs))))
    f, tt, sxx = signal.spectrogram(a, fs=fs, nperseg=nper, noverlap=nper * 3 // 4,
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
        ax0.axvspan(still[0], still[1], color="tab:green", alpha=0.15,
                    label=f"longest still part {still[0]:.1f}–{still[1]:.1f} s")
    ax0.set_ylabel("RMS (m/s²)")
    ax0.legend(fontsize=7, loc="best")
    ax0.sharex(ax1)
    m = f <= fmax
    mesh = ax1.pcolormesh(tt + seg.time_s[0], f[m], 10 * np.log10(sxx[m] + 1e-20),
                          shading="auto")
    fig.colorbar(mesh, ax=ax1, label=SPECTROGRAM_COLORBAR_LABEL)
    ax1.set_ylabel("frequency (Hz)")
    ax1.set_xlabel("time (s)")
    ax0.set_title(
        f"{recording.provenance.get('source', '')}\n{recording.metadata.get('vertical_method', '')}",
        fontsize=8,
    )
    mw = fw <= fmax
    ax2.semilogy(fw[mw], pw[mw])
    ax2.set_xlabel("frequency (Hz)")
    ax2.set_ylabel("PSD ((m/s²)²/Hz)")
    ax2.grid(True, which="both", alpha=0.3)
    return fig

