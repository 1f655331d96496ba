"""Ingest hashes each new file once: the "stored already?" hash is the one the raw store
keeps it under (it hashed every new file a second time while copying it)."""

from __future__ import annotations

import hashlib
import zipfile

import pedsense.store.raw as raw
from pedsense.crowd.pipeline import ingest_paths
from pedsense.store import Store

from .conftest import FAST, write_variants


def test_each_new_file_and_zip_member_is_hashed_once(tmp_path, base_crowd, monkeypatch):
    # the files are written just now: count them settled (see raw._RACY_NS), as files
    # written some time before an ingest are
    monkeypatch.setattr(raw, "_RACY_NS", 0, raising=False)
    monkeypatch.setattr(raw, "_RACY_WHOLE_SECONDS_NS", 0, raising=False)
    recs = tmp_path / "recs"
    paths = write_variants(recs, base_crowd, 5)
    with zipfile.ZipFile(recs / "two.zip", "w") as zf:  # two more recordings, in a zip
        for p in paths[3:]:
            zf.write(p, f"z/{p.name}")
            zf.write(p.with_suffix(".json"), f"z/{p.with_suffix('.json').name}")
            p.unlink()
            p.with_suffix(".json").unlink()
    expected = {hashlib.sha256(p.read_bytes()).hexdigest() for p in paths[:3]}
    with zipfile.ZipFile(recs / "two.zip") as zf:
        expected |= {hashlib.sha256(zf.read(f"z/{p.name}")).hexdigest() for p in paths[3:]}
    calls = {"sha256": 0}
    real = hashlib.sha256

    class _Hashlib:
        @staticmethod
        def sha256(*args: bytes):  # noqa: ANN205
            calls["sha256"] += 1
            return real(*args)

    monkeypatch.setattr(raw, "hashlib", _Hashlib)  # every raw-file hash is the raw module's
    with Store(f"sqlite:///{tmp_path / 'm.db'}", raw_dir=tmp_path / "raw", durable=False) as s:
        s.add_bridge("B", span_m=33.0)
        rep = ingest_paths(s, "B", [recs], identify_options=FAST)
        assert rep.stored == 5 and not rep.failed
        assert calls["sha256"] == 5, calls  # was 10: once to look up, once to store
        # content-addressed: each stored file is named by the SHA-256 of its bytes
        assert {r.sha256 for r in s.recordings("B")} == expected
        assert s.check_raw(deep=True) == []
        # again: every file is found stored by its one hash, and nothing else is hashed
        calls["sha256"] = 0
        again = ingest_paths(s, "B", [recs], identify_options=FAST)
        assert again.duplicates == 5 and calls["sha256"] == 5
