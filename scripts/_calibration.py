"""What the white-noise calibration scripts share: fitting log10(rate) = c0 + c1 s + c2 s^2
to counts per independent bin, and printing the fit and the table rows
(``calibrate_noise_peaks.py``, ``calibrate_pair_noise.py``)."""

from __future__ import annotations

import numpy as np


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
