"""peak_records' rows are named tuples, so storing them cannot swap label and uncertainty."""

import numpy as np

from pedsense.crowd import PeakRecord, peak_records
from pedsense.signal import identify
from pedsense.store import PeakRow


def _record():
    from pedsense.recordings import Recording

    fs, n = 100.0, 2200
    t = np.arange(n) / fs
    rng = np.random.default_rng(3)
    a = 0.02 * np.sin(2 * np.pi * 3.59 * t) + 0.001 * rng.standard_normal(n)
    return Recording(t, a, fs)


def test_rows_are_named_and_store_by_name():
    ident = identify(_record(), use_metadata=False)
    rows = peak_records(ident, 16)
    assert rows and all(isinstance(r, PeakRecord) for r in rows)
    first = rows[0]
    assert first.label == "mode" and abs(first.frequency_hz - 3.59) < 0.02
    assert first == (first.frequency_hz, first.amplitude, first.snr, first.uncertainty_hz,
                     first.label)                       # still the documented tuple order
    stored = PeakRow(**first._asdict())
    assert (stored.label, stored.uncertainty_hz) == ("mode", first.uncertainty_hz)
    assert stored.frequency_hz == first.frequency_hz and stored.snr == first.snr
