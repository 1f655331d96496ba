"""``bridge_status`` returns one typed result, :class:`BridgeStatus`, whose ``to_dict()`` is what
``pedsense bridge status --json`` prints (it returned a ``(dict, Tracking | None)`` pair until
2026-12-22)."""

from __future__ import annotations

import json

from pedsense.crowd import BridgeStatus, bridge_status
from pedsense.store import Store

from .conftest import FAST, write_variants


def test_a_bridge_without_recordings_has_no_tracking_and_no_flags(tmp_path, db):
    with Store(db, raw_dir=tmp_path / "raw") as store:
        status = bridge_status(store, "b")  # the store's own spelling comes back
    assert isinstance(status, BridgeStatus)
    assert status.bridge == "B" and status.recordings == 0
    assert status.tracking is None and status.flags == () and status.modes == ()
    d = status.to_dict()
    assert d["modes"] == [] and d["windows"] == [] and d["baseline"] is None and "scheme" not in d


def test_to_dict_is_what_the_cli_prints(tmp_path, base_crowd, run_cli, db):
    recs = tmp_path / "recs"
    write_variants(recs, base_crowd, 10)
    with Store(db, raw_dir=tmp_path / "raw") as store:
        from pedsense.crowd import ingest_paths

        ingest_paths(store, "B", [recs], identify_options=FAST)
        status = bridge_status(store, "B", scheme="1", baseline=2, min_window_recordings=2)
    assert status.recordings == 10 and status.tracking is not None
    assert status.modes == status.consensus.modes and status.flags == status.tracking.flags
    assert [m["frequency_hz"] for m in status.to_dict()["modes"]] == [
        m.frequency_hz for m in status.modes]
    res = run_cli("bridge", "status", "B", "--db", db, "--window", "1", "--baseline-windows", "2",
                  "--min-window-recordings", "2", "--json")
    assert res.code == 0, res.err
    printed = json.loads(res.out)
    assert printed == json.loads(json.dumps(status.to_dict()))
