"""The p-value of a mode found in a record of the walker's own gait motion.

A walker's phone on its owner's body records the body's gait (1.4-6.3 m/s^2 in the strongest
pacing line of a real walk), a broadband motion that white noise does not describe. The noise
p-value of step 9 (:func:`pedsense.signal.peaks.false_alarm_probability`) is the chance that
*white noise* makes a peak that strong; in such a record an artefact of the gait or the phone
at 33 dB got p = 1e-39. So where identification reads a record as the walker's own gait
(:data:`pedsense.signal.identify.GAIT_MOTION_MPS2`, ``GAIT_RMS_MPS2``), each mode's p-value is
the larger of the white-noise one and :func:`gait_p_value`: the share of real walking crossings
read as own gait that hold an artefact (a mode more than 3 % from every mode of the bridge)
at least that strong, measured with ``scripts/calibrate_gait_peaks.py``.

The table rows ``(s, p)`` say: in p of such crossings the strongest artefact reached s dB or
more. They are conservative empirical p-values ((k + 1) / (n + 1) of n crossings), so no
strength makes p smaller than 1 / (n + 1).

Its domain: 400 crossings of 22 s (100 Hz) made from four real walks (two phones in hand, two
in a front pocket; Oxford step-counter DataSet, Oxford-step-counter/DataSet on GitHub, CC BY
4.0) time-warped to cadences of 0.88-1.30x, over the paper's bridge at 1 N ambient. 387 of them
were read as own gait and held 169 artefacts and 10 true modes. Judged by a table made from the
other three walks, 2 of the 169 artefacts got p < 0.01 (57 with the white-noise p-value) and the
true modes 0.06-0.35 (``scripts/calibrate_gait_peaks.py --holdout``). Other phones, placements,
gaits and record lengths may differ; the table is a statement about those walks, not a law.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: ``(SNR dB, p)``: p of the real own-gait crossings hold an artefact of at least that SNR
#: (``python scripts/calibrate_gait_peaks.py``; see the module docstring).
GAIT_FALSE_MODE_TABLE: tuple[tuple[float, float], ...] = (
    (12.0, 0.283505),  # 110 of 388
    (13.0, 0.177835),  # 69 of 388
    (14.0, 0.121134),  # 47 of 388
    (15.0, 0.077320),  # 30 of 388
    (16.0, 0.056701),  # 22 of 388
    (17.0, 0.038660),  # 15 of 388
    (18.0, 0.028351),  # 11 of 388
    (19.0, 0.015464),  # 6 of 388
    (20.0, 0.012887),  # 5 of 388
    (21.0, 0.007732),  # 3 of 388
    (22.0, 0.007732),  # 3 of 388
    (23.0, 0.007732),  # 3 of 388
    (24.0, 0.005155),  # 2 of 388
    (25.0, 0.005155),  # 2 of 388
    (26.0, 0.005155),  # 2 of 388
    (27.0, 0.005155),  # 2 of 388
    (28.0, 0.002577),  # 1 of 388
    (29.0, 0.002577),  # 1 of 388
    (30.0, 0.002577),  # 1 of 388
    (31.0, 0.002577),  # 1 of 388
    (32.0, 0.002577),  # 1 of 388
    (33.0, 0.002577),  # 1 of 388
    (34.0, 0.002577),  # 1 of 388
    (35.0, 0.002577),  # 1 of 388
    (36.0, 0.002577),  # 1 of 388
    (37.0, 0.002577),  # 1 of 388
    (38.0, 0.002577),  # 1 of 388
    (39.0, 0.002577),  # 1 of 388
    (40.0, 0.002577),  # 1 of 388
)


def gait_p_value(snr_db: float,
                 table: Sequence[tuple[float, float]] = GAIT_FALSE_MODE_TABLE) -> float:
    """The chance that a record of the walker's own gait holds an artefact of ``snr_db`` or more:
    the table's p at the largest SNR of the table not above ``snr_db`` (a step function, so
    never smaller than the measured share); 1 below the table's first row; ``nan`` SNR: 1."""
    if not table or not np.isfinite(snr_db):
        return 1.0
    s = np.array([r[0] for r in table])
    p = np.array([r[1] for r in table])
    i = int(np.searchsorted(s, snr_db, side="right")) - 1
    return 1.0 if i < 0 else float(p[i])
