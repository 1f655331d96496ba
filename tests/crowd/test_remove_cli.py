"""`pedsense bridge recordings` and `bridge remove-recordings`: a folder ingested into the
wrong bridge is found by its files, removed there and ingested into the right one."""

from __future__ import annotations

import json

import pytest

from pedsense.cli.bridge import parse_recording_ids
from pedsense.errors import InputError
from pedsense.store import Store

from .conftest import write_variants


def _ids(run_cli, db, bridge):
    r = run_cli("bridge", "recordings", bridge, "--db", db, "--json")
    assert r.code == 0, r.err
    return [rec["id"] for rec in json.loads(r.out)]


def test_move_a_folder_ingested_into_the_wrong_bridge(tmp_path, run_cli, db, base_crowd):
    assert run_cli("bridge", "add", "Right", "--span", "33", "--db", db).code == 0
    paths = write_variants(tmp_path / "recs", base_crowd, 4)
    other = write_variants(tmp_path / "other", base_crowd, 2, seed=3)
    assert run_cli("ingest", tmp_path / "recs", *other, "--bridge", "B", "--db", db,
                   "--quick", "-q").code == 0
    listing = run_cli("bridge", "recordings", "B", "--db", db)
    assert listing.code == 0 and "6 recording(s)" in listing.out
    assert all(p.name in listing.out for p in paths)
    recs = json.loads(run_cli("bridge", "recordings", "B", "--db", db, "--json").out)
    assert [r["start_time"] for r in recs] == sorted(r["start_time"] for r in recs)
    assert all(r["identified_frequencies_hz"] is not None for r in recs)

    dry = run_cli("bridge", "remove-recordings", "B", "--files", tmp_path / "recs",
                  "--dry-run", "--db", db)
    assert dry.code == 0, dry.err
    assert "would remove 4 recording(s) of bridge 'B'; nothing removed (--dry-run)" in dry.out
    assert len(_ids(run_cli, db, "B")) == 6
    gone = run_cli("bridge", "remove-recordings", "B", "--files", tmp_path / "recs", "--db", db)
    assert gone.code == 0, gone.err
    assert "removed 4 recording(s) of bridge 'B'; 2 left" in gone.out
    with Store(db) as store:
        assert sorted(r.source_name for r in store.recordings("B")) == [p.name for p in other]
    ok = run_cli("ingest", tmp_path / "recs", "--bridge", "Right", "--db", db, "--quick", "-q")
    assert ok.code == 0 and "4 stored, 0 already ingested" in ok.out
    # files of the folder that are not stored on B are named, not an error
    mixed = run_cli("bridge", "remove-recordings", "B", "--files", other[0], paths[0],
                    "--db", db)
    assert mixed.code == 0, mixed.err
    assert f"{paths[0]}: not stored for bridge 'B' (by its bytes); left alone" in mixed.out
    assert "removed 1 recording(s) of bridge 'B'; 1 left" in mixed.out


def test_remove_by_id_and_bad_input(tmp_path, run_cli, db, base_crowd):
    write_variants(tmp_path / "recs", base_crowd, 3)
    assert run_cli("ingest", tmp_path / "recs", "--bridge", "B", "--db", db, "--quick",
                   "-q").code == 0
    ids = sorted(_ids(run_cli, db, "B"))
    assert run_cli("bridge", "add", "C", "--span", "20", "--db", db).code == 0
    for args, message in [
        (["x"], "not a recording id or range: 'x'"),
        (["5-2"], "not a recording range: '5-2'"),
        ([str(ids[-1] + 50)], f"no recording with id {ids[-1] + 50}; nothing removed"),
    ]:
        r = run_cli("bridge", "remove-recordings", "B", *args, "--db", db)
        assert r.code == 2 and message in r.err, r.err
    r = run_cli("bridge", "remove-recordings", "C", str(ids[0]), "--db", db)
    assert r.code == 2 and f"recording {ids[0]} is of bridge 'B', not 'C'" in r.err
    r = run_cli("bridge", "remove-recordings", "C", "--files", tmp_path / "recs", "--db", db)
    assert r.code == 2 and "none of the 3 file(s) found is stored for bridge 'C'" in r.err
    assert len(_ids(run_cli, db, "B")) == 3  # nothing removed by any of these
    r = run_cli("bridge", "remove-recordings", "B", f"{ids[0]}-{ids[1]}", "--db", db)
    assert r.code == 0 and "removed 2 recording(s) of bridge 'B'; 1 left" in r.out
    assert _ids(run_cli, db, "B") == ids[2:]


def test_parse_recording_ids():
    assert parse_recording_ids(["12", "3-5,9", " 7 "]) == [(12, 12), (3, 5), (9, 9), (7, 7)]
    for bad in ("0", "2-", "-4", "1.5", "3-1"):
        with pytest.raises(InputError, match="not a recording"):
            parse_recording_ids([bad])


def test_a_range_is_the_bridges_own_ids_when_two_bridges_alternate(tmp_path, run_cli, db,
                                                                  base_crowd):
    """Ids are shared by all bridges: ingesting into B and C in turn gives B ids 1, 3, 5, and
    a range 1-5 of B meant its own three, not 'recording 2 is of bridge C'."""
    assert run_cli("bridge", "add", "C", "--span", "20", "--db", db).code == 0
    paths = write_variants(tmp_path / "recs", base_crowd, 6)
    for k, p in enumerate(paths):
        assert run_cli("ingest", p, "--bridge", "BC"[k % 2], "--db", db, "--quick",
                       "-q").code == 0
    b_ids, c_ids = _ids(run_cli, db, "B"), _ids(run_cli, db, "C")
    assert sorted(b_ids + c_ids) == list(range(min(b_ids + c_ids), max(b_ids + c_ids) + 1))
    lo, hi = min(b_ids), max(b_ids)
    r = run_cli("bridge", "remove-recordings", "B", f"{lo}-{hi}", "--db", db)
    assert r.code == 0, r.err
    assert "removed 3 recording(s) of bridge 'B'; 0 left" in r.out
    assert sorted(_ids(run_cli, db, "C")) == sorted(c_ids)
    r = run_cli("bridge", "remove-recordings", "B", f"{lo}-{hi}", "--db", db)
    assert r.code == 2 and f"no recording of bridge 'B' has an id in {lo}-{hi}" in r.err
    for huge in ("99999999999999999999999", "2147483648"):
        r = run_cli("bridge", "remove-recordings", "C", huge, "--dry-run", "--db", db)
        assert r.code == 2 and f"no recording with id {huge}; nothing removed" in r.err, r.err
    r = run_cli("bridge", "remove-recordings", "C", f"1-{huge}", "--dry-run", "--db", db)
    assert r.code == 0 and "would remove 3 recording(s) of bridge 'C'" in r.out, r.err


def test_rename_respan_and_remove_a_bridge(tmp_path, run_cli, db, base_crowd):
    write_variants(tmp_path / "recs", base_crowd, 2)
    assert run_cli("ingest", tmp_path / "recs", "--bridge", "B", "--db", db, "--quick",
                   "-q").code == 0
    r = run_cli("bridge", "set", "B", "--rename", "Millbrook", "--span", "34", "--db", db)
    assert r.code == 0, r.err
    assert "bridge 'B' is now 'Millbrook'" in r.out
    assert "span 34 m (was 33 m)" in r.out
    assert "its 2 stored recording(s) were identified with the span 33 m" in r.out
    listed = json.loads(run_cli("bridge", "list", "--db", db, "--json").out)
    assert [(x["name"], x["span_m"], x["recordings"]) for x in listed] == [("Millbrook", 34.0, 2)]
    r = run_cli("bridge", "remove", "Millbrook", "--db", db)
    assert r.code == 2 and "has 2 recording(s)" in r.err and "nothing removed" in r.err
    r = run_cli("bridge", "remove", "millbrook", "--with-recordings", "--db", db)
    assert r.code == 0 and "removed bridge 'Millbrook' and its 2 recording(s)" in r.out
    assert json.loads(run_cli("bridge", "list", "--db", db, "--json").out) == []


def test_prune_raw_deletes_only_files_no_recording_refers_to(tmp_path, run_cli, db, base_crowd):
    import os
    import time

    assert run_cli("bridge", "add", "C", "--span", "20", "--db", db).code == 0
    paths = write_variants(tmp_path / "recs", base_crowd, 3)
    for bridge in ("B", "C"):  # paths[0] is stored for both bridges, once in the raw folder
        assert run_cli("ingest", *(paths if bridge == "B" else paths[:1]), "--bridge", bridge,
                       "--db", db, "--quick", "-q").code == 0
    r = run_cli("bridge", "remove-recordings", "B", "--files", *paths, "--db", db)
    assert r.code == 0 and "raw files stay until `pedsense bridge prune-raw`" in r.out
    with Store(db) as store:
        raw = store.raw.root
        blobs = [p for _, p in store.raw.iter_blobs()]
    assert len(blobs) == 3
    r = run_cli("bridge", "prune-raw", "--db", db)  # all written within the hour: kept
    assert r.code == 0 and "no raw file to delete" in r.out
    old = time.time() - 7200
    for p in blobs:
        os.utime(p, (old, old))
    r = run_cli("bridge", "prune-raw", "--dry-run", "--db", db)
    assert r.code == 0 and "would delete 2 raw file(s)" in r.out and "nothing deleted" in r.out
    assert all(p.exists() for p in blobs)
    r = run_cli("bridge", "prune-raw", "--db", db)
    assert r.code == 0 and f"deleted 2 raw file(s) no recording refers to, in {raw}" in r.out
    with Store(db) as store:
        assert store.check_raw(deep=True) == []  # C's recording still has its file
        (kept,) = store.recordings("C")
        assert kept.raw_path.is_file() and sum(1 for _ in store.raw.iter_blobs()) == 1
