"""One recording that reaches the store as two different files is stored once: a CSV and
the same CSV zipped, an export folder and its zip. The store keys files by their bytes
(SHA-256), which differ; ``signal_fingerprint`` keys the decoded samples. Before, both were
stored, and the consensus counted that crossing twice. Through the real ``pedsense ingest``
and a SQLite store."""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from pedsense.crowd.pipeline import signal_fingerprint
from pedsense.recordings.io import read_recording
from pedsense.recordings.recording import Recording
from pedsense.store import Store

from .conftest import write_variants

sys.path.insert(0, str(Path(__file__).parents[1] / "recordings"))
from recfixtures import phyphox_folder, walk, zip_folder  # noqa: E402


def _ingest(run_cli, db, *paths):
    res = run_cli("ingest", *paths, "--bridge", "B", "--db", db, "--quick")
    assert res.code == 0, res.err
    return " ".join(res.out.split())


def _count(db: str) -> int:
    with Store(db) as store:
        return store.recording_count("B")


@pytest.mark.parametrize("csv_first", [True, False])
def test_a_csv_and_the_same_csv_zipped_are_one_recording(tmp_path, run_cli, db, base_crowd,
                                                         csv_first):
    (csv,) = write_variants(tmp_path / "recs", base_crowd, 1)
    z = tmp_path / "zipped.zip"
    with zipfile.ZipFile(z, "w") as zf:  # the CSV alone, without its JSON sidecar
        zf.write(csv, csv.name)
    first, second = (csv, z) if csv_first else (z, csv)
    assert "1 stored" in _ingest(run_cli, db, first)
    text = _ingest(run_cli, db, second)
    assert "0 stored, 1 already ingested" in text, text
    assert f"{second.name}: the same samples as recording" in text, text
    assert "from another file" in text
    assert _count(db) == 1
    with Store(db) as store:
        (rec,) = store.recordings("B")
    assert rec.source_name == first.name
    assert len(list(Store(db).raw.iter_blobs())) == 1  # the second file is not kept either


def test_an_export_folder_and_its_zip_in_one_call_are_one_recording(tmp_path, run_cli, db):
    folder = phyphox_folder(tmp_path / "exp", walk(duration_s=12.0))
    z = zip_folder(folder, tmp_path / "exp.zip", "finder")
    text = _ingest(run_cli, db, folder, z)
    assert "1 stored, 1 already ingested" in text, text
    assert "exp.zip: the same samples as recording" in text, text
    assert _count(db) == 1


def test_distinct_crossings_are_all_stored(tmp_path, run_cli, db, base_crowd):
    """Twelve simulated crossings (some of one bridge and pedestrian, each with its own
    noise) and their copies: each crossing once."""
    paths = write_variants(tmp_path / "recs", base_crowd, 12)
    copies = tmp_path / "copies"
    copies.mkdir()
    for p in paths[:5]:
        arr = np.loadtxt(p, delimiter=",", skiprows=1)
        # the same samples written with other text (more digits, another header order
        # is not allowed by the format, so only the number formatting changes)
        lines = p.read_text().splitlines()
        body = "\n".join(",".join(f"{v:.17g}" for v in row) for row in arr)
        (copies / p.name).write_text(lines[0] + "\n" + body + "\n")
        (copies / p.name).with_suffix(".json").write_bytes(p.with_suffix(".json").read_bytes())
    assert "12 stored" in _ingest(run_cli, db, tmp_path / "recs")
    text = _ingest(run_cli, db, copies)
    assert "0 stored, 5 already ingested" in text, text
    assert _count(db) == 12


def test_the_fingerprint_keys_samples_not_bytes_or_clock(tmp_path, base_crowd):
    (csv,) = write_variants(tmp_path / "recs", base_crowd, 1)
    rec = read_recording(csv)
    fp = signal_fingerprint(rec)
    assert len(fp) == 64 and fp == fp.lower()
    shifted = Recording(rec.time_s + 100.0, rec.acceleration_mps2, rec.sample_rate_hz,
                        metadata={"activity": "jumping"})
    assert signal_fingerprint(shifted) == fp  # its own clock and metadata do not count
    a = rec.acceleration_mps2.copy()
    a[len(a) // 2] += 1e-6  # one sample 1e-6 m/s^2 off: another recording
    assert signal_fingerprint(Recording(rec.time_s, a, rec.sample_rate_hz)) != fp
    tiny = rec.acceleration_mps2 * (1 + 1e-15)  # the last bits of another machine's maths
    assert signal_fingerprint(Recording(rec.time_s, tiny, rec.sample_rate_hz)) == fp
    assert signal_fingerprint(Recording(rec.time_s[:-1], rec.acceleration_mps2[:-1],
                                        rec.sample_rate_hz)) != fp

