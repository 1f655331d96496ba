"""What the white-noise calibration scripts share: fitting log10(rate) = c0 + c1 s + c2 s^2
to counts per independent bin, and printing the fit and the table rows
(``calibrate_noise_peaks.py``, ``calibrate_pair_noise.py``)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from pedsense.recordings import Recording
from pedsense.signal.identify import band_bins
from pedsense.signal.peaks import resolve_band
from pedsense.signal.spectrum import spectrum
from pedsense.signal.types import Spectrum

FS = 100.0


class NoiseSpectra:
    """White-noise records (100 Hz) of ``duration_s`` until ``n_bins`` independent bins of the
    default band (1-45 Hz) are covered: iterating yields each record, its spectrum and the
    band; ``covered`` is the bins covered so far."""

    def __init__(self, duration_s: float, n_bins: float, rng: np.random.Generator) -> None:
        self.n, self.n_bins, self.rng, self.covered = int(duration_s * FS), n_bins, rng, 0.0

    def __iter__(self) -> Iterator[tuple[Recording, Spectrum, tuple[float, float]]]:
        while self.covered < self.n_bins:
            x = self.rng.standard_normal(self.n)
            rec = Recording(time_s=np.arange(self.n) / FS, acceleration_mps2=x, sample_rate_hz=FS)
            spec = spectrum(rec)
            band = resolve_band(spec, None)
            self.covered += band_bins(spec, band)
            yield rec, spec, band


def fit_rate(T: float, grid: np.ndarray, cnt: np.ndarray, covered: float) -> tuple[float, ...]:
    """Fit the counts ``cnt`` at thresholds ``grid`` over ``covered`` bins (weighted by counts,
    cells with 5 or more); prints each cell's count and the fit's deviation from it, and
    returns the table row ``(T, c0, c1, c2)``."""
    ok = cnt >= 5
    c = np.polyfit(grid[ok], np.log10(cnt[ok] / covered), 2, w=np.sqrt(cnt[ok]))
    dev = 10 ** np.polyval(c, grid) / np.maximum(cnt / covered, 1e-300) - 1
    print(f"T = {T:g} s, {covered:.3g} bins: " + " ".join(
        f"{g:g}:{n}({d:+.0%})" for g, n, d, o in zip(grid, cnt, dev, ok, strict=True) if o))
    return (T, c[2], c[1], c[0])


def print_rows(rows: list[tuple[float, ...]]) -> None:
    """The rows as the table's source lines."""
    for T, c0, c1, c2 in rows:
        print(f"    ({T:.1f}, {c0:.4f}, {c1:.5f}, {c2:.6f}),")
