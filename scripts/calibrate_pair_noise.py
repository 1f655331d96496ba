"""Re-measure ``pedsense.signal.humps.PAIR_NOISE_RATE_TABLE`` on white noise.

For each record length T, white-noise records (100 Hz) go through the peak picker and
``find_hump_pairs`` (split unit 1/T) until ``--bins`` independent bins of the 1-45 Hz band
are covered; the rate of pairs per bin whose weaker hump has >= 8 dB and whose SNR sum is
>= s is fitted as log10(rate) = c0 + c1 s + c2 s^2 (weighted by counts). Prints the
measured counts, the fit's deviation from them, and the table rows. The shipped table was
made with the defaults (10 million bins per length; ~10 min on one core).

    python scripts/calibrate_pair_noise.py [--bins 1e7] [--lengths 4,6,8,11,16,22,32,45,64,90]
"""

from __future__ import annotations

import argparse

import numpy as np
from _calibration import NoiseSpectra, fit_rate, print_rows

from pedsense.signal.humps import PAIR_CALIBRATED_WEAKER_DB, find_hump_pairs
from pedsense.signal.peaks import find_peaks, noise_floor


def pairs_of_noise(duration_s: float, n_bins: float, seed: int = 0):
    """(weaker, stronger) SNRs of every white-noise pair, and the bins covered."""
    out = []
    rng = np.random.default_rng([int(duration_s * 1000), seed])
    records = NoiseSpectra(duration_s, n_bins, rng)
    for rec, spec, band in records:
        peaks = find_peaks(spec, band_hz=band, floor=noise_floor(spec), min_snr_db=6.0)
        for h in find_hump_pairs(spec, peaks, crossing_s=rec.duration_s):
            a, b = h.left.snr_db, h.right.snr_db
            out.append((min(a, b), max(a, b)))
    return np.array(out).reshape(-1, 2), records.covered


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bins", type=float, default=1e7)
    ap.add_argument("--lengths", default="4,6,8,11,16,22,32,45,64,90")
    args = ap.parse_args()
    grid = np.arange(18.0, 28.01, 0.5)
    rows = []
    for T in (float(t) for t in args.lengths.split(",")):
        pairs, covered = pairs_of_noise(T, args.bins)
        weaker, total = pairs[:, 0], pairs.sum(axis=1)
        cnt = np.array([np.sum((weaker >= PAIR_CALIBRATED_WEAKER_DB) & (total >= g)) for g in grid])
        rows.append(fit_rate(T, grid, cnt, covered))
    print_rows(rows)


if __name__ == "__main__":
    main()
