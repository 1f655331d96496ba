"""Deterministic synthetic recordings for the store tests (also used by worker subprocesses)."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

from pedsense.store import IngestItem, PeakRow, RecordingInfo

T0 = datetime(2026, 3, 1, 8, 0, tzinfo=UTC)


def make_item(i: int, n_peaks: int = 4, *, bridge_shift: float = 0.0) -> IngestItem:
    """A deterministic synthetic recording number ``i`` (unique bytes, info, peaks)."""
    raw = f"time,acc\n# synthetic recording {i}\n".encode() + bytes([i % 251]) * (64 + i % 17)
    info = RecordingInfo(
        start_time=T0 + timedelta(minutes=i),
        duration_s=22.0,
        sample_rate_hz=100.0,
        format="simulated",
        device=f"phone-{i % 3}",
        activity=("walking", "standing", "jumping")[i % 3],
        pedestrian_mass_kg=None if i % 4 == 0 else 50.0 + i % 40,
        source_name=f"rec{i:05d}.csv",
        metadata={"i": i, "seed": i * 7},
    )
    peaks = [
        PeakRow(
            frequency_hz=3.5 + bridge_shift + 0.001 * i + 2.0 * k,
            amplitude=1.0 / (k + 1),
            snr=None if k == 3 else 10.0 - k,
            label=("mode", "pacing", "harmonic", "")[k % 4],
            uncertainty_hz=None if k == 2 else 0.01 * (k + 1),
        )
        for k in range(n_peaks)
    ]
    return IngestItem(raw, info, peaks)
