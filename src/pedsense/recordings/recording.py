"""The one in-memory type for a vertical-acceleration record: :class:`Recording`.

Readers of phone files and the simulator both produce it, so simulated and
real data take the same road into identification.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from pedsense.errors import RecordingError

#: What the sensor rode on, the values of ``metadata["activity"]``: a person standing,
#: jumping or walking (the paper's three models), or ``"deck"``, a sensor lying on the
#: deck or fixed to the bridge, which adds no body mass.
ACTIVITIES = ("standing", "jumping", "walking", "deck")


@dataclass(frozen=True, eq=False)
class Recording:
    """A vertical acceleration time series felt by one pedestrian (or one sensor).

    Attributes
    ----------
    time_s
        Sample instants in seconds, strictly increasing. Uniform within each
        continuous segment; a jump larger than twice the nominal step is a gap
        (see :meth:`segments`).
    acceleration_mps2
        Vertical acceleration in m/s^2, upward positive, gravity removed.
    sample_rate_hz
        Nominal (uniform) sample rate of the samples in ``time_s``.
    metadata
        What is known about the record: ``format``, ``device``,
        ``vertical_method``, ``activity`` (one of :data:`ACTIVITIES`), ``pedestrian_mass_kg``,
        ``speed_mps``, ``span_m``, ``raw_sample_rate_hz``, ... (free-form).
    provenance
        Where it came from: ``source`` (file path or ``"simulation"``),
        ``sha256`` of the raw file, the processing steps applied.
    """

    time_s: np.ndarray
    acceleration_mps2: np.ndarray
    sample_rate_hz: float
    metadata: Mapping[str, Any] = field(default_factory=dict)
    provenance: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = np.ascontiguousarray(self.time_s, dtype=float)
        a = np.ascontiguousarray(self.acceleration_mps2, dtype=float)
        name = self.provenance.get("source", "recording") if self.provenance else "recording"
        if t.ndim != 1 or a.ndim != 1:
            raise RecordingError(f"{name}: time and acceleration must be 1-D arrays")
        if t.size != a.size:
            raise RecordingError(
                f"{name}: {t.size} time stamps but {a.size} acceleration samples"
            )
        if t.size < 2:
            raise RecordingError(f"{name}: needs at least 2 samples, got {t.size}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
            raise RecordingError(f"{name}: contains NaN or infinite values")
        if np.any(np.diff(t) <= 0):
            raise RecordingError(f"{name}: time stamps are not strictly increasing")
        fs = float(self.sample_rate_hz)
        if not np.isfinite(fs) or fs <= 0:
            raise RecordingError(f"{name}: sample rate must be positive, got {self.sample_rate_hz}")
        t.setflags(write=False)
        a.setflags(write=False)
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "acceleration_mps2", a)
        object.__setattr__(self, "sample_rate_hz", fs)
        object.__setattr__(self, "metadata", dict(self.metadata))
        object.__setattr__(self, "provenance", dict(self.provenance))

    def __repr__(self) -> str:
        src = self.provenance.get("source", "?")
        return (
            f"Recording({self.n_samples} samples, {self.sample_rate_hz:.6g} Hz, "
            f"{self.duration_s:.3f} s, source={src!r})"
        )

    @property
    def n_samples(self) -> int:
        return int(self.time_s.size)

    @property
    def duration_s(self) -> float:
        """Span covered by the samples, including one sample interval (N / fs for a uniform record)."""
        return float(self.time_s[-1] - self.time_s[0]) + 1.0 / self.sample_rate_hz

    def gap_indices(self, max_gap_factor: float = 2.0) -> np.ndarray:
        """Indices ``i`` where ``time_s[i+1] - time_s[i]`` exceeds ``max_gap_factor / fs``."""
        return np.flatnonzero(np.diff(self.time_s) > max_gap_factor / self.sample_rate_hz)

    def segments(self, max_gap_factor: float = 2.0) -> list[Recording]:
        """Split at gaps into continuous pieces (a record without gaps returns ``[self]``).

        Pieces with fewer than 2 samples are dropped.
        """
        cuts = self.gap_indices(max_gap_factor)
        if cuts.size == 0:
            return [self]
        bounds = np.concatenate(([0], cuts + 1, [self.n_samples]))
        out = []
        for k, (lo, hi) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
            if hi - lo >= 2:
                prov = dict(self.provenance)
                prov["segment"] = k
                out.append(
                    replace(
                        self,
                        time_s=self.time_s[lo:hi],
                        acceleration_mps2=self.acceleration_mps2[lo:hi],
                        provenance=prov,
                    )
                )
        return out

    def longest_segment(self, max_gap_factor: float = 2.0) -> Recording:
        """The longest continuous piece (the whole record when there are no gaps)."""
        return max(self.segments(max_gap_factor), key=lambda r: r.n_samples)

    def window(self, start_s: float, end_s: float) -> Recording:
        """The samples at ``start_s <= t < end_s``, seconds on the record's own clock (``time_s``,
        the time axis of ``pedsense inspect --plot``); the provenance notes the window.

        A window that is not ``start < end`` (finite) raises :class:`InputError`; one that holds
        fewer than 2 samples, :class:`RecordingError`.
        """
        from pedsense.errors import InputError

        a, b = float(start_s), float(end_s)
        if not (np.isfinite(a) and np.isfinite(b) and a < b):
            raise InputError(f"a window needs a finite start before its end, got {start_s} to {end_s} s")
        keep = (self.time_s >= a) & (self.time_s < b)
        name = self.provenance.get("source", "recording")
        t0, t1 = float(self.time_s[0]), float(self.time_s[-1])
        if int(keep.sum()) < 2:
            raise RecordingError(f"{name}: the window {a:g}-{b:g} s holds {int(keep.sum())} "
                                 f"sample(s); the record runs from {t0:.2f} to {t1:.2f} s")
        prov = dict(self.provenance)
        prov["window_s"] = [a, b]
        return replace(self, time_s=self.time_s[keep], acceleration_mps2=self.acceleration_mps2[keep],
                       provenance=prov)
