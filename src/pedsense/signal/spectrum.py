"""Spectra of vertical acceleration: the paper's Hann-windowed FFT amplitude spectrum, and Welch PSD."""

from __future__ import annotations

import numpy as np
import scipy.signal

from pedsense.errors import InputError
from pedsense.recordings.recording import Recording
from pedsense.signal.types import Spectrum, SpectrumKind


def _as_signal(
    signal: Recording | np.ndarray, sample_rate_hz: float | None
) -> tuple[np.ndarray, float]:
    if isinstance(signal, Recording):
        if sample_rate_hz is not None and not np.isclose(sample_rate_hz, signal.sample_rate_hz):
            raise InputError(
                f"sample_rate_hz={sample_rate_hz} contradicts the recording's {signal.sample_rate_hz} Hz"
            )
        return np.asarray(signal.acceleration_mps2, float), float(signal.sample_rate_hz)
    if sample_rate_hz is None:
        raise InputError("sample_rate_hz is required when the signal is a plain array")
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1:
        raise InputError(f"signal must be 1-D, got shape {x.shape}")
    fs = float(sample_rate_hz)
    if not np.isfinite(fs) or fs <= 0:
        raise InputError(f"sample rate must be positive, got {sample_rate_hz}")
    if not np.all(np.isfinite(x)):
        raise InputError("signal contains NaN or infinite values")
    return x, fs


def spectrum(
    signal: Recording | np.ndarray,
    sample_rate_hz: float | None = None,
    *,
    kind: SpectrumKind = "amplitude",
    window: str = "hann",
    detrend: str | None = "linear",
    zero_pad: int = 1,
    segment_s: float | None = None,
) -> Spectrum:
    """One-sided spectrum of ``signal`` (a :class:`Recording` or an array sampled at ``sample_rate_hz``).

    Parameters
    ----------
    kind
        ``"amplitude"``: the paper's method, FFT of the whole record times a window,
        scaled to m/s^2 so that a bin-centred sinusoid of amplitude A reads A
        (``2 |X_k| / sum(w)``). ``"psd"``: Welch power spectral density in
        (m/s^2)^2/Hz with 50 % overlapping segments of ``segment_s`` seconds
        (default: a quarter of the record).
    window
        Any :func:`scipy.signal.get_window` name; ``"hann"`` (default) as in the paper.
    detrend
        ``"linear"`` (default), ``"constant"`` or ``None``.
    zero_pad
        Integer FFT length factor (amplitude spectra only). Interpolates the
        spectrum; it does not add resolution, so ``resolution_hz`` stays 1/T.

    Returns
    -------
    Spectrum
        Always carries ``resolution_hz`` (1/T, or 1/segment for Welch).
    """
    x, fs = _as_signal(signal, sample_rate_hz)
    n = x.size
    if n < 8:
        raise InputError(f"need at least 8 samples for a spectrum, got {n}")
    if int(zero_pad) != zero_pad or zero_pad < 1:
        raise InputError(f"zero_pad must be a positive integer, got {zero_pad}")
    if detrend not in ("linear", "constant", None):
        raise InputError(f"detrend must be 'linear', 'constant' or None, got {detrend!r}")
    try:
        scipy.signal.get_window(window, 8)
    except ValueError as exc:
        raise InputError(f"unknown window {window!r}") from exc

    if kind == "amplitude":
        if detrend is not None:
            x = scipy.signal.detrend(x, type=detrend)
        w = scipy.signal.get_window(window, n, fftbins=False) if window != "boxcar" else np.ones(n)
        nfft = int(zero_pad) * n
        spec = np.fft.rfft(x * w, n=nfft)
        amp = 2.0 * np.abs(spec) / np.sum(w)
        amp[0] *= 0.5
        if nfft % 2 == 0:
            amp[-1] *= 0.5
        freq = np.fft.rfftfreq(nfft, d=1.0 / fs)
        return Spectrum(
            frequency_hz=freq,
            amplitude=amp,
            resolution_hz=fs / n,
            bin_spacing_hz=fs / nfft,
            kind="amplitude",
            window=window,
            sample_rate_hz=fs,
            n_samples=n,
        )
    if kind == "psd":
        nperseg = n // 4 if segment_s is None else int(round(segment_s * fs))
        if nperseg < 8 or nperseg > n:
            raise InputError(
                f"Welch segment of {nperseg} samples does not fit a record of {n} samples"
            )
        freq, psd = scipy.signal.welch(
            x, fs=fs, window=window, nperseg=nperseg, noverlap=nperseg // 2,
            detrend=detrend if detrend is not None else False, scaling="density",
        )
        return Spectrum(
            frequency_hz=freq,
            amplitude=psd,
            resolution_hz=fs / nperseg,
            bin_spacing_hz=fs / nperseg,
            kind="psd",
            window=window,
            sample_rate_hz=fs,
            n_samples=n,
        )
    raise InputError(f"kind must be 'amplitude' or 'psd', got {kind!r}")
