"""The p-value of a mode found in a record of the walker's own gait motion.

A walker's phone on its owner's body records the body's gait (1.4-6.3 m/s^2 in the strongest
pacing line of a real walk), a broadband motion that white noise does not describe. The noise
p-value of step 9 (:func:`pedsense.signal.peaks.false_alarm_probability`) is the chance that
*white noise* makes a peak that strong; in such a record an artefact of the gait or the phone
at 33 dB got p = 1e-39. So where identification reads a record as the walker's own gait
(:data:`pedsense.signal.identify.GAIT_MOTION_MPS2`, ``GAIT_RMS_MPS2``), or finds a record of no
declared activity (or declared walking) moving at a gait's level without a comb
(:func:`motion_beside_line_rms` at least :data:`GAIT_MOTION_BESIDE_LINE_RMS_MPS2`), each mode's
p-value is the larger of the white-noise one and :func:`gait_p_value`: the share of real
walking crossings that hold an artefact (a mode more than 3 % from every mode of the bridge)
at least that strong, measured with ``scripts/calibrate_gait_peaks.py``.

The table rows ``(s, p)`` say: in p of such crossings the strongest artefact reached s dB or
more. They are conservative empirical p-values ((k + 1) / (n + 1) of n crossings), so no
strength makes p smaller than 1 / (n + 1).

Its domain: 400 crossings of 22 s at 100 Hz, band 1-45 Hz, made from four real walks (two
phones in hand, two in a front pocket; Oxford step-counter DataSet, Oxford-step-counter/DataSet
on GitHub, CC BY 4.0) time-warped to cadences of 0.88-1.30x, over the paper's bridge at 1 N
ambient. All 400 get the gait's p-value (398 read as own gait, 2 at a gait's level without a
comb); they held 173 artefacts and 12 true modes. Judged by a table made from the other three
walks (``scripts/calibrate_gait_peaks.py --holdout``), 2 of the 400 records held an artefact
with p < 0.01 (59 of the 173 artefacts had it with the white-noise p-value) and 21
(5.3 %) one with p < 0.05: the front-pocket walks 11.1 and 8.7 %, the in-hand ones 1.9 and 0.9 %. The true
modes got 0.06-0.35. The 400 are overlapping windows of four 3-minute walks, so the table's
resolution (1/401) is finer than its accuracy. A band wider than 1-45 Hz raises p as for white
noise (:func:`gait_p_value`); a record upsampled from a slower phone can hold images above the
sensor's own Nyquist, strong enough to reach the table's floor. Other phones, placements, gaits
and record lengths may differ; the table is a statement about those walks, not a law.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pedsense.recordings.recording import Recording
from pedsense.signal.types import Spectrum

#: A record of no declared activity (or declared walking) whose motion outside its strongest
#: line above 1 Hz (RMS, m/s^2, :func:`motion_beside_line_rms`) reaches this moves at a
#: walker's own gait level: the 400 real crossings of ``scripts/calibrate_gait_peaks.py`` read
#: 0.55 or more (1st percentile 0.66, median 1.58); the 690 simulated records of validate seeds
#: 2026 / 4242 at most 0.08 (walkers), 0.07 (jumpers), 0.003 (standing); the three jumpers of
#: the crowd draws that reach 1.4 m/s^2 RMS 0.02-0.18 (the record's plain RMS mistook two of
#: them for a walk).
GAIT_MOTION_BESIDE_LINE_RMS_MPS2 = 0.45
#: ... with the strongest line taken as +-this (Hz), or +-2 bins (a Hann line's main lobe) in a
#: record shorter than 2 / 0.15 = 13 s.
GAIT_LINE_HALF_WIDTH_HZ = 0.15

#: ``(SNR dB, p)``: p of the real walking crossings the gait's p-value applies to hold an
#: artefact of at least that SNR (``python scripts/calibrate_gait_peaks.py``; see the module
#: docstring).
GAIT_FALSE_MODE_TABLE: tuple[tuple[float, float], ...] = (
    (12.0, 0.279302),  # 112 of 401
    (13.0, 0.177057),  # 71 of 401
    (14.0, 0.119701),  # 48 of 401
    (15.0, 0.074813),  # 30 of 401
    (16.0, 0.054863),  # 22 of 401
    (17.0, 0.037406),  # 15 of 401
    (18.0, 0.027431),  # 11 of 401
    (19.0, 0.014963),  # 6 of 401
    (20.0, 0.012469),  # 5 of 401
    (21.0, 0.007481),  # 3 of 401
    (22.0, 0.007481),  # 3 of 401
    (23.0, 0.007481),  # 3 of 401
    (24.0, 0.004988),  # 2 of 401
    (25.0, 0.004988),  # 2 of 401
    (26.0, 0.004988),  # 2 of 401
    (27.0, 0.004988),  # 2 of 401
    (28.0, 0.002494),  # 1 of 401
    (29.0, 0.002494),  # 1 of 401
    (30.0, 0.002494),  # 1 of 401
    (31.0, 0.002494),  # 1 of 401
    (32.0, 0.002494),  # 1 of 401
    (33.0, 0.002494),  # 1 of 401
    (34.0, 0.002494),  # 1 of 401
    (35.0, 0.002494),  # 1 of 401
    (36.0, 0.002494),  # 1 of 401
    (37.0, 0.002494),  # 1 of 401
    (38.0, 0.002494),  # 1 of 401
    (39.0, 0.002494),  # 1 of 401
    (40.0, 0.002494),  # 1 of 401
)


#: The band the table was measured over (Hz): the default 1 Hz to 0.9 x Nyquist of 100 Hz records.
GAIT_TABLE_BAND_HZ = (1.0, 45.0)


def gait_p_value(snr_db: float, table: Sequence[tuple[float, float]] = GAIT_FALSE_MODE_TABLE,
                 band_hz: tuple[float, float] | None = None) -> float:
    """The chance that a record of the walker's own gait holds an artefact of ``snr_db`` or more:
    the table's p at the largest SNR of the table not above ``snr_db`` (a step function, so
    never smaller than the measured share); 1 below the table's first row; ``nan`` SNR: 1.

    ``band_hz``: the band searched. A band wider than the table's :data:`GAIT_TABLE_BAND_HZ`
    holds more bins where an artefact can stand, so p grows as it does for white noise,
    1 - (1 - p)^(w / 44) for a band w Hz wide; a narrower band keeps the table's p."""
    if not table or not np.isfinite(snr_db):
        return 1.0
    s = np.array([r[0] for r in table])
    p = np.array([r[1] for r in table])
    i = int(np.searchsorted(s, snr_db, side="right")) - 1
    if i < 0:
        return 1.0
    widen = 1.0 if band_hz is None else max(1.0, (band_hz[1] - band_hz[0])
                                            / (GAIT_TABLE_BAND_HZ[1] - GAIT_TABLE_BAND_HZ[0]))
    return float(p[i]) if widen == 1.0 else float(1.0 - (1.0 - p[i]) ** widen)


def motion_beside_line_rms(rec: Recording, spec: Spectrum) -> float:
    """The record's RMS (m/s^2) outside its strongest line above 1 Hz (+-
    :data:`GAIT_LINE_HALF_WIDTH_HZ`, at least the line's main lobe): the RMS times the square
    root of the share of the spectrum's power above 0.5 Hz that lies outside that line. A
    walker's gait moves the phone broadly; a jump's free decay or a resonant bridge puts nearly
    everything into one line."""
    f = spec.frequency_hz
    power = spec.amplitude.astype(float) ** 2
    above = np.flatnonzero(f > 1.0)
    total = float(power[f > 0.5].sum())
    if above.size == 0 or total <= 0.0:
        return 0.0
    top = above[int(np.argmax(power[above]))]
    half = max(GAIT_LINE_HALF_WIDTH_HZ, 2.0 * spec.resolution_hz)  # the line's main lobe at least
    line = float(power[np.abs(f - f[top]) <= half + 1e-9 * half].sum())
    return float(np.std(rec.acceleration_mps2) * np.sqrt(max(0.0, 1.0 - line / total)))
