"""The two estimators the reproduction compares.

``paper``
    What the paper did (§3.2, Table 3): a Hann-windowed FFT amplitude spectrum
    of the whole 22 s record, and the frequency of the spectral peak read off
    near each bridge frequency, i.e. an FFT *bin* (resolution 1/T). For modes
    n >= 2 of a walking record the paper takes the midpoint of the two camel
    humps (§3.4). Knowing roughly where to look is part of that method: it
    searches a band around each true frequency, so it is a reproduction tool,
    not a blind identifier.
``pedsense``
    :func:`pedsense.signal.identify`, blind except for the activity hint. Its
    bridge frequencies are matched to the true ones only *afterwards*, to name
    which identified frequency is f_b1, f_b2, f_b3.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pedsense.recordings.recording import Recording
from pedsense.signal import spectrum as _spectrum
from pedsense.signal.types import Spectrum

#: half-width of the search band of the paper method, relative to the true frequency
SEARCH_FRACTION = 0.05
#: a matched pedsense frequency must lie within this fraction of the true one
MATCH_FRACTION = 0.05


def hann_spectrum(signal: Recording | np.ndarray, sample_rate_hz: float | None = None) -> Spectrum:
    """The paper's spectrum: Hann window, whole record, amplitude, mean removed."""
    return _spectrum(signal, sample_rate_hz, kind="amplitude", window="hann", detrend="constant")


def local_maxima(amplitude: np.ndarray) -> np.ndarray:
    """Indices of bins strictly higher than the left neighbour and not lower than the right."""
    a = np.asarray(amplitude)
    k = np.arange(1, a.size - 1)
    return k[(a[k] > a[k - 1]) & (a[k] >= a[k + 1])]


def _peaks_in(spec: Spectrum, lo: float, hi: float) -> np.ndarray:
    f = spec.frequency_hz
    pk = local_maxima(spec.amplitude)
    return pk[(f[pk] >= lo) & (f[pk] <= hi)]


def paper_bin(spec: Spectrum, f_true_hz: float, fraction: float = SEARCH_FRACTION) -> float | None:
    """Frequency of the highest local maximum within ``f_true*(1 ± fraction)`` (an FFT bin)."""
    if f_true_hz >= spec.nyquist_hz:
        return None
    pk = _peaks_in(spec, f_true_hz * (1 - fraction), f_true_hz * (1 + fraction))
    if pk.size == 0:
        return None
    return float(spec.frequency_hz[pk[np.argmax(spec.amplitude[pk])]])


def paper_hump_midpoint(spec: Spectrum, f_true_hz: float, split_hz: float) -> float | None:
    """Camel hump (§3.4): midpoint of the two highest local maxima within f ± (split + 2 Δf).

    ``split_hz`` is n v/(2L). With only one local maximum in the window, its bin.
    """
    if f_true_hz >= spec.nyquist_hz:
        return None
    half = split_hz + 2.0 * spec.resolution_hz
    pk = _peaks_in(spec, f_true_hz - half, f_true_hz + half)
    if pk.size == 0:
        return paper_bin(spec, f_true_hz)
    if pk.size == 1:
        return float(spec.frequency_hz[pk[0]])
    two = pk[np.argsort(spec.amplitude[pk])[-2:]]
    return float(spec.frequency_hz[two].mean())


def paper_method(
    recording: Recording | np.ndarray,
    true_hz: Sequence[float],
    *,
    sample_rate_hz: float | None = None,
    walking_speed_mps: float | None = None,
    span_m: float | None = None,
) -> list[float | None]:
    """The paper's identification of each of ``true_hz`` (None above Nyquist / no peak).

    With ``walking_speed_mps`` and ``span_m`` (a walking record), modes n >= 2
    use the camel-hump midpoint with split n v/(2L).
    """
    spec = hann_spectrum(recording, sample_rate_hz)
    out: list[float | None] = []
    for n, f in enumerate(true_hz, start=1):
        if walking_speed_mps and span_m and n >= 2:
            out.append(paper_hump_midpoint(spec, f, n * walking_speed_mps / (2 * span_m)))
        else:
            out.append(paper_bin(spec, f))
    return out


@dataclass(frozen=True)
class PedsenseEstimate:
    """pedsense's identification, with its bridge frequencies matched to the true modes."""

    matched_hz: list[float | None]  # one per true frequency
    bridge_frequencies_hz: list[float]  # everything identify() called a bridge frequency
    pacing_hz: float | None
    resolution_hz: float


def match(found: Sequence[float], true_hz: Sequence[float],
          fraction: float = MATCH_FRACTION) -> list[float | None]:
    """For each true frequency the nearest found one within ``fraction`` of it, else None."""
    out: list[float | None] = []
    arr = np.asarray(list(found), float)
    for f in true_hz:
        if arr.size == 0:
            out.append(None)
            continue
        j = int(np.argmin(np.abs(arr - f)))
        out.append(float(arr[j]) if abs(arr[j] - f) <= fraction * f else None)
    return out


def blind_identify(recording: Recording, **hints: Any) -> Any:
    """:func:`pedsense.signal.identify` on ``recording`` stripped of its metadata.

    A simulated recording carries its own truth in its metadata; identification
    gets only the explicit ``hints`` (activity, speed, span, ...).
    """
    from pedsense.signal import identify

    bare = Recording(recording.time_s, recording.acceleration_mps2, recording.sample_rate_hz,
                     {}, dict(recording.provenance))
    return identify(bare, **{k: v for k, v in hints.items() if v is not None})


def pedsense_estimate(
    recording: Recording, true_hz: Sequence[float], *, activity: str | None = None,
    **hints: Any,
) -> PedsenseEstimate:
    """Run :func:`pedsense.signal.identify` blind (no metadata) plus the given hints."""
    idn = blind_identify(recording, activity=activity, **hints)
    found = [float(f) for f in idn.bridge_frequencies_hz]
    return PedsenseEstimate(match(found, true_hz), found, idn.pacing_hz, float(idn.resolution_hz))


def error_pct(estimate: float | None, truth: float | None) -> float | None:
    """Signed relative error in percent (None when either is missing)."""
    if estimate is None or truth is None:
        return None
    return 100.0 * (estimate - truth) / truth


def newmark_apparent_hz(frequency_hz: float | Sequence[float], time_step_s: float) -> np.ndarray:
    """Where Newmark's average-acceleration rule puts a mode of ``frequency_hz`` (GUIDE §5).

    f̄ = arctan(π f Δt) / (π Δt): the period elongation of the integrator, so a
    32.34 Hz mode integrated at 1 ms appears at 32.23 Hz.
    """
    f = np.asarray(frequency_hz, dtype=float)
    return np.arctan(np.pi * f * time_step_s) / (np.pi * time_step_s)
