"""Figures for ``pedsense inspect --plot``: spectrogram and spectrum of a recording.

matplotlib is imported inside the function, so importing this module is cheap.
"""

from __future__ import annotations

import os

import numpy as np

from pedsense.recordings.recording import Recording


def plot_inspection(
    recording: Recording, path: str | os.PathLike, max_frequency_hz: float | None = None
) -> None:
    """Save a two-panel figure (spectrogram over time, Welch spectrum) of the longest segment.

    The frequency axis stops at ``max_frequency_hz`` (default: the raw sensor's
    Nyquist frequency, capped at 50 Hz).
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
    f, tt, sxx = signal.spectrogram(a, fs=fs, nperseg=nper, noverlap=nper * 3 // 4)
    fw, pw = signal.welch(a, fs=fs, nperseg=int(min(a.size, max(16, round(20 * fs)))))
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), constrained_layout=True)
    m = f <= fmax
    ax1.pcolormesh(tt + seg.time_s[0], f[m], 10 * np.log10(sxx[m] + 1e-20), shading="auto")
    ax1.set_ylabel("frequency (Hz)")
    ax1.set_xlabel("time (s)")
    ax1.set_title(
        f"{recording.provenance.get('source', '')}\n{recording.metadata.get('vertical_method', '')}",
        fontsize=8,
    )
    mw = fw <= fmax
    ax2.semilogy(fw[mw], pw[mw])
    ax2.set_xlabel("frequency (Hz)")
    ax2.set_ylabel("PSD ((m/s²)²/Hz)")
    ax2.grid(True, which="both", alpha=0.3)
    fig.savefig(os.fspath(path), dpi=110)
    plt.close(fig)
