"""Re-measure ``pedsense.signal.peaks.NOISE_PEAK_RATE_TABLE`` on white noise.

For each record length T, white-noise records (100 Hz) go through the peak picker
(``find_peaks`` over the running-median floor, log-parabola SNR) until ``--bins`` independent
bins of the 1-45 Hz band are covered; the rate of peaks per bin with SNR >= s dB is fitted as
log10(rate) = c0 + c1 s + c2 s^2 (weighted by counts) over s = 9-14 dB. Prints the measured
counts, the fit's deviation from them, and the table rows. The shipped tables were made with
``--bins 2e6`` (about 20 min on one core); ``--widened`` runs it over the noise floor widened
with the frequency that a fixed sensor's record is judged against
(``noise_floor(relative_window=FLOOR_RELATIVE_WINDOW)``), for ``NOISE_PEAK_RATE_TABLE_WIDENED``.

    python scripts/calibrate_noise_peaks.py [--bins 2e6]
        [--lengths 4,6,8,11,16,22,32,45,64,90,128,180,256] [--widened]
"""

from __future__ import annotations

import argparse

import numpy as np
from _calibration import NoiseSpectra, fit_rate, print_rows

from pedsense.signal.peaks import FLOOR_RELATIVE_WINDOW, find_peaks, noise_floor

GRID_DB = np.arange(9.0, 14.01, 0.5)


def peaks_of_noise(duration_s: float, n_bins: float, seed: int = 0, widened: bool = False):
    """SNRs (dB) of every white-noise peak of 6 dB or more, and the bins covered; ``widened``:
    over the fixed sensor's widened floor."""
    out = []
    rng = np.random.default_rng([int(duration_s * 1000), seed, 1])
    records = NoiseSpectra(duration_s, n_bins, rng)
    for _, spec, band in records:
        floor = noise_floor(spec, band_hz=band,
                            relative_window=FLOOR_RELATIVE_WINDOW if widened else 0.0)
        out.extend(p.snr_db for p in find_peaks(spec, band_hz=band, floor=floor, min_snr_db=6.0))
    return np.asarray(out), records.covered


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bins", type=float, default=2e6)
    ap.add_argument("--lengths", default="4,6,8,11,16,22,32,45,64,90,128,180,256")
    ap.add_argument("--widened", action="store_true",
                    help="over the widened floor of a fixed sensor's record")
    args = ap.parse_args()
    rows = []
    for T in (float(t) for t in args.lengths.split(",")):
        snr, covered = peaks_of_noise(T, args.bins, widened=args.widened)
        cnt = np.array([np.sum(snr >= g) for g in GRID_DB])
        rows.append(fit_rate(T, GRID_DB, cnt, covered))
    print_rows(rows)


if __name__ == "__main__":
    main()
