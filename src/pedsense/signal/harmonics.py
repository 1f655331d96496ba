"""Regress a walker's pacing lines out of the record before looking for the bridge.

A walker's record is dominated by the pacing harmonics k f_p, often 30-50 dB
above everything else. Blanking them (``pacing.harmonic_of``) keeps them out of
the bridge list but not their Hann skirts: a bridge mode a few bins from a
strong harmonic sits on the harmonic's leakage and is lost (measured: f_b1 =
4.37 Hz, 0.37 Hz above 2 f_p of a 10.7 s crossing, was a 2 dB bump on a
-30 dB skirt and never became a peak).

:func:`remove_lines` fits, by least squares, each line as a sinusoid at its
known frequency whose amplitude and phase vary slowly over the record,

    x(t) ~ sum_k sum_{j=0..J} cos(j pi t / T) (a_kj cos 2 pi f_k t + b_kj sin 2 pi f_k t),

and subtracts the fit. The cosine envelope basis (J = 4 by default) holds the
modulation a moving pedestrian imposes on a line: the force enters mode n
through sin(n pi x(t) / L) and the phone sees it through the same mode shape,
so a crossing modulates every line by sin^2(pi t / T) = (1 - cos(2 pi t / T)) / 2
for mode 1 and by cos(4 pi t / T) terms for mode 2. A line removed this way
takes about +-J / (2T) with it, inside the pacing blank of 2.5 bins.
"""

from __future__ import annotations

import numpy as np

from pedsense.errors import InputError
from pedsense.signal._blas import single_thread_blas

#: Envelope terms beyond the constant (cos(j pi t / T), j = 1..J).
DEFAULT_ENVELOPE_TERMS = 4


def remove_lines(
    values: np.ndarray,
    sample_rate_hz: float,
    frequencies_hz: list[float] | tuple[float, ...] | np.ndarray,
    *,
    envelope_terms: int = DEFAULT_ENVELOPE_TERMS,
) -> np.ndarray:
    """``values`` minus a least-squares fit of slowly modulated sinusoids at ``frequencies_hz``.

    The mean is removed too. Lines at or above Nyquist, or closer together than
    the envelope resolution (``(envelope_terms + 1) / T``), are an error: their
    basis functions would be nearly collinear.
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or x.size < 8 or not np.all(np.isfinite(x)):
        raise InputError("remove_lines needs a finite 1-D record of at least 8 samples")
    if not sample_rate_hz > 0:
        raise InputError(f"sample rate must be positive, got {sample_rate_hz}")
    if envelope_terms < 0:
        raise InputError(f"envelope_terms must be >= 0, got {envelope_terms}")
    f = np.unique(np.asarray(frequencies_hz, dtype=float))
    y = x - x.mean()
    if f.size == 0:
        return y
    duration = x.size / sample_rate_hz
    if np.any(f <= 0) or np.any(f >= 0.5 * sample_rate_hz):
        raise InputError("line frequencies must lie between 0 Hz and Nyquist")
    if f.size > 1 and np.min(np.diff(f)) < (envelope_terms + 1) / duration:
        raise InputError("lines closer than the envelope resolution cannot be separated")
    t = np.arange(x.size) / sample_rate_hz
    env = np.cos(np.pi * np.outer(t / duration, np.arange(envelope_terms + 1)))
    cols = []
    for fk in f:
        w = 2.0 * np.pi * fk * t
        cols.append(env * np.cos(w)[:, None])
        cols.append(env * np.sin(w)[:, None])
    a = np.hstack(cols)
    with single_thread_blas():
        coef, *_ = np.linalg.lstsq(a, y, rcond=None)
        return y - a @ coef
