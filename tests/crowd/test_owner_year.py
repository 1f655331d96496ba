"""A bridge owner's weekly `pedsense bridge status` over many weeks: a flagged mode is summed up
(first and latest flag, whether it is still out of its band) instead of one line per window,
the latest windows are a table, a bridge with too few recordings a week is told which window
would do, --since/--until keep the bridge's baseline, plots are the format asked for, and an
interrupted ingest says what it stored."""

from __future__ import annotations

import json
import os
from datetime import UTC, datetime, timedelta

import numpy as np
import pytest

from pedsense.recordings.pedsense_csv import write_pedsense_csv

T0 = datetime(2025, 12, 22, tzinfo=UTC)  # a Monday
F1, F2 = 3.59, 14.37
DROP_WEEK = 16  # mode 1 falls by 2.5 % from this week on (0-based)


def _fill(store, bridge: str, weeks: int, per_week: int, seed: int) -> None:
    """Walkers' recordings of ``bridge`` (two modes and a pacing line each), spread over each
    week; mode 1 drops by 2.5 % from week DROP_WEEK on."""
    from pedsense.store import IngestItem, PeakRow, RecordingInfo

    rng = np.random.default_rng(seed)
    items = []
    for w in range(weeks):
        for k in range(per_week):
            f1 = F1 * (0.975 if w >= DROP_WEEK else 1.0)
            peaks = [PeakRow(m * (1 + 0.004 * rng.standard_normal()), 0.1, 25.0, "mode", 0.01 * m / 3)
                     for m in (f1, F2)]
            peaks.append(PeakRow(rng.uniform(1.6, 2.4), 1.0, 40.0, "pacing", 0.01))
            t = T0 + timedelta(days=7 * w + 7 * (k + 0.5) / per_week)
            info = RecordingInfo(start_time=t, duration_s=22.0, sample_rate_hz=100.0,
                                 format="simulated", activity="walking",
                                 metadata={"start_time_source": "recording"})
            items.append(IngestItem(f"{bridge} {w} {k}\n".encode(), info, peaks))
    store.ingest_many(bridge, items)


@pytest.fixture(scope="module")
def year_db(tmp_path_factory):
    """Two bridges: "Millbrook", 26 weeks of 6 recordings, mode 1 down 2.5 % from week 16;
    "Crane Lane", 36 weeks of 2 recordings (mode 1 down too: it is never compared weekly)."""
    from pedsense.store import Store

    tmp = tmp_path_factory.mktemp("owner")
    url = f"sqlite:///{tmp / 'year.db'}"
    with Store(url, raw_dir=tmp / "raw", create=True) as store:
        store.add_bridge("Millbrook", span_m=33.0)
        store.add_bridge("Crane Lane", span_m=45.0)
        _fill(store, "Millbrook", 26, 6, seed=1)
        _fill(store, "Crane Lane", 36, 2, seed=2)
    return url


def test_flags_are_summed_up_per_mode_and_the_latest_windows_tabled(run_cli, year_db):
    r = run_cli("bridge", "status", "Millbrook", "--db", year_db, "--json")
    assert r.code == 0, r.err
    st = json.loads(r.out)
    drop = (T0 + timedelta(weeks=DROP_WEEK)).date().isoformat()
    flagged = sorted({f["window"]["start"][:10] for f in st["flags"] if f["mode"] == 1})
    assert flagged[0] == drop and len(flagged) == 26 - DROP_WEEK  # every week after the drop
    assert all(f["mode"] == 1 for f in st["flags"])
    assert all(f["n_recordings"] == 6 for f in st["flags"])

    r = run_cli("bridge", "status", "Millbrook", "--db", year_db)
    assert r.code == 0, r.err
    lines = r.out.splitlines()
    # one summary for mode 1 with its first and latest flag, not ten FLAG lines
    heads = [x for x in lines if x.lstrip().startswith("FLAG:")]
    assert len(heads) == 1, r.out
    assert heads[0].startswith(f"  FLAG: mode 1 (baseline {st['baseline']['modes'][0]['frequency_hz']:.4f} Hz) "
                               f"left its band in 10 of the 10 windows compared since {drop}; "
                               "out of it in the latest 10 compared in a row"), r.out
    first = [x for x in lines if x.startswith("    first:  ")]
    latest = [x for x in lines if x.startswith("    latest: ")]
    assert first == [f"    first:  {st['flags'][0]['message']}"]
    assert latest == [f"    latest: {st['flags'][-1]['message']}"]
    assert " of 6 recordings)" in first[0]
    assert "baseline modes (the flags and the table count these): mode 1 " in r.out
    # the table: the latest 8 of 26 weeks, a row each, the flagged ones marked
    at = lines.index("  the latest 8 of 26 windows (--all-windows lists every one; --json and "
                     "--plot have them all):")
    rows = lines[at + 2:at + 10]
    assert [x.split()[0] for x in rows] == [w["start"][:10] for w in st["windows"][-8:]]
    assert all("FLAG" in x.split("%")[1] for x in rows), rows  # mode 1 column: flagged
    assert len(lines) < 30, r.out

    r = run_cli("bridge", "status", "Millbrook", "--db", year_db, "--all-windows")
    assert r.code == 0, r.err
    lines = r.out.splitlines()
    at = lines.index("  the 26 window(s):")
    rows = lines[at + 2:]
    assert [x.split()[0] for x in rows] == [w["start"][:10] for w in st["windows"]]
    assert [x.endswith("base") for x in rows] == [w["in_baseline"] for w in st["windows"]]


def test_a_bridge_with_too_few_recordings_a_week_is_told_a_window_that_compares(run_cli, year_db):
    r = run_cli("bridge", "status", "Crane Lane", "--db", year_db)
    assert r.code == 0, r.err
    hint = [x for x in r.out.splitlines() if "recordings a day, --window" in x]
    assert len(hint) == 1, r.out
    days = int(hint[0].split("--window ")[1].split()[0])
    assert days % 7 == 0 and days > 7
    # the window it names compares most windows after the baseline
    r = run_cli("bridge", "status", "Crane Lane", "--db", year_db, "--window", str(days), "--json")
    assert r.code == 0, r.err
    after = [w for w in json.loads(r.out)["windows"] if not w["in_baseline"]]
    compared = [w for w in after if w["comparisons"][0]["status"] == "compared"]
    assert len(compared) >= 0.7 * len(after) and len(after) >= 2
    r = run_cli("bridge", "status", "Crane Lane", "--db", year_db, "--window", str(days))
    assert "recordings a day, --window" not in r.out
    assert f"{days}-day window(s) tracked" in r.out


def test_since_and_until_show_a_period_against_the_bridges_own_baseline(run_cli, year_db):
    full = json.loads(run_cli("bridge", "status", "Millbrook", "--db", year_db, "--json").out)
    since = (T0 + timedelta(weeks=DROP_WEEK - 2)).date().isoformat()
    until = (T0 + timedelta(weeks=DROP_WEEK + 3)).date().isoformat()
    r = run_cli("bridge", "status", "Millbrook", "--db", year_db, "--json", "--since", since,
                "--until", until)
    assert r.code == 0, r.err
    st = json.loads(r.out)
    assert st["recordings"] == 5 * 6
    assert st["baseline"] == full["baseline"]  # the first weeks of the whole history
    assert [w["start"] for w in st["windows"]] == [w["start"] for w in full["windows"]
                                                   if since <= w["start"][:10] < until]
    assert st["flags"] == [f for f in full["flags"] if since <= f["window"]["start"][:10] < until]
    assert len(st["flags"]) == 3
    # the owner's view in the week of the drop: one window flagged so far
    drop = (T0 + timedelta(weeks=DROP_WEEK)).date().isoformat()
    r = run_cli("bridge", "status", "Millbrook", "--db", year_db, "--until",
                (T0 + timedelta(weeks=DROP_WEEK + 1)).date().isoformat())
    assert r.code == 0, r.err
    f0 = st["baseline"]["modes"][0]["frequency_hz"]
    assert (f"FLAG: mode 1 (baseline {f0:.4f} Hz) left its band in the latest window compared "
            f"({drop}); shift ") in r.out, r.out
    r = run_cli("bridge", "status", "Millbrook", "--db", year_db, "--since", since)
    assert r.code == 0, r.err
    assert "baseline: the windows (before those shown) from 2025-12-22" in r.out
    assert f"recording(s) since {since}, span" in r.out
    for args, says in ((("--since", "2026-13-01"), "--since must be an ISO 8601 date or time"),
                       (("--since", until, "--until", since),
                        f"--until ({since}) must be after --since ({until})")):
        r = run_cli("bridge", "status", "Millbrook", "--db", year_db, *args)
        assert r.code == 2 and says in r.err and len(r.err.strip().splitlines()) == 1, r.err


@pytest.mark.parametrize(("suffix", "magic"), [(".pdf", b"%PDF"), (".svg", b"<?xml"),
                                               (".jpg", b"\xff\xd8"), (".png", b"\x89PNG")])
def test_the_history_plot_is_written_in_the_format_its_name_says(run_cli, year_db, tmp_path,
                                                                 suffix, magic):
    # it was always a PNG: the temporary file's .png suffix chose the format
    out = tmp_path / f"history{suffix}"
    r = run_cli("bridge", "status", "Millbrook", "--db", year_db, "--plot", out)
    assert r.code == 0, r.err
    assert out.read_bytes().startswith(magic)
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temporary file left


def test_save_says_what_it_stored(run_cli, year_db, tmp_path):
    import shutil

    db = tmp_path / "copy.db"
    shutil.copy(year_db.removeprefix("sqlite:///"), db)
    r = run_cli("bridge", "status", "Crane Lane", "--db", f"sqlite:///{db}", "--save")
    assert r.code == 0, r.err
    assert "  saved 36 window(s) to the store's history tables" in r.out


def _phone_csvs(folder, base_crowd, n):
    """``n`` pedsense CSVs whose sidecars carry no start time (a phone without a clock of its
    own), their modification times a day apart."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(n):
        d, rec = base_crowd[i % len(base_crowd)]
        a = rec.acceleration_mps2 * (1 + 0.001 * i)
        p = folder / f"phone-{i:02d}.csv"
        write_pedsense_csv(p, rec.time_s, [a], {"pedestrians": [{"activity": "walking"}]})
        t = (datetime(2026, 5, 4, 12, tzinfo=UTC) + timedelta(days=i)).timestamp()
        os.utime(p, (t, t))
        paths.append(p)
    return paths


def test_ingest_names_ten_file_time_starts_and_counts_the_rest(tmp_path, run_cli, db, base_crowd):
    _phone_csvs(tmp_path / "week", base_crowd, 12)
    r = run_cli("ingest", tmp_path / "week", "--bridge", "B", "--db", db, "--quick")
    assert r.code == 0, r.err
    named = [x for x in r.out.splitlines() if "(the recording has no clock of its own)" in x]
    assert len(named) == 10
    assert named[0].endswith("phone-00.csv: start time 2026-05-04T12:00:00+00:00 is the file's "
                             "modification time (the recording has no clock of its own)"), named
    assert ("... and 2 more recording(s) whose start time is a file's time (counted below; "
            "their times are in the store's metadata)") in r.out
    assert "note: 12 of the 12 stored recording(s) have no clock of their own" in r.out


def test_an_interrupted_ingest_says_what_it_stored(tmp_path, run_cli, db, base_crowd, monkeypatch):
    import pedsense.crowd.pipeline as pipeline

    paths = _phone_csvs(tmp_path / "week", base_crowd, 3)

    def interrupted(*_a, **_k):
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(pipeline, "run_tasks", interrupted)
        r = run_cli("ingest", tmp_path / "week", "--bridge", "B", "--db", db, "--quick")
    assert r.code == 130
    assert r.err.strip() == ("interrupted after identifying 0 of 3 file(s); nothing stored: "
                             "rerun the same command to ingest them")

    real = pipeline.ingest_processed

    def store_one_then_stop(store, bridge, processed, *, progress=None, **kw):
        real(store, bridge, processed[:1], progress=progress, **kw)
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(pipeline, "ingest_processed", store_one_then_stop)
        r = run_cli("ingest", tmp_path / "week", "--bridge", "B", "--db", db, "--quick")
    assert r.code == 130
    assert r.err.strip() == ("interrupted while storing: 1 of 3 file(s) handled (stored or found "
                             "stored already), the rest not: rerun the same command, which skips "
                             "the stored ones")
    r = run_cli("ingest", tmp_path / "week", "--bridge", "B", "--db", db, "--quick")
    assert r.code == 0, r.err
    assert "2 stored, 1 already ingested, 0 failed" in r.out
    assert paths[0].name in r.out  # the one stored before the interruption


def test_history_csv_is_the_json_windows_one_row_per_mode(run_cli, year_db, tmp_path):
    import csv

    out = tmp_path / "sheets" / "history.csv"
    r = run_cli("bridge", "status", "Millbrook", "--db", year_db, "--csv", out, "--json")
    assert r.code == 0, r.err
    status = json.loads(r.out)
    with open(out, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    n_modes = len(status["baseline"]["modes"])
    assert n_modes == 2 and len(rows) == len(status["windows"]) * n_modes
    for row in rows:
        w = next(w for w in status["windows"] if w["start"] == row["window_start"])
        c = w["comparisons"][int(row["mode"]) - 1]
        assert int(row["n_recordings"]) == w["n_recordings"]
        assert row["status"] == c["status"] and (row["flagged"] == "True") == c["flagged"]
        if c["frequency_hz"] is None:
            assert row["frequency_hz"] == "" and row["shift_pct"] == ""
        else:
            assert float(row["shift_pct"]) == pytest.approx(c["shift_pct"], rel=1e-12)
    flagged = {(r["window_start"], int(r["mode"])) for r in rows if r["flagged"] == "True"}
    assert flagged == {(f["window"]["start"], f["mode"]) for f in status["flags"]}
    assert len(flagged) >= 5  # mode 1's drop from week 16 on
    # a folder for a file: refused before any work, nothing written
    (tmp_path / "adir").mkdir()
    bad = run_cli("bridge", "status", "Millbrook", "--db", year_db, "--csv", tmp_path / "adir")
    assert bad.code == 2 and "--csv" in bad.err and "is a folder" in bad.err


def test_a_baseline_period_instead_of_leading_windows(run_cli, year_db):
    r = run_cli("bridge", "status", "Millbrook", "--db", year_db, "--json",
                "--baseline-since", "2025-12-22", "--baseline-until", "2026-03-02")
    assert r.code == 0, r.err
    status = json.loads(r.out)
    assert status["baseline"]["window"] == {"start": "2025-12-22T00:00:00+00:00",
                                            "end": "2026-03-02T00:00:00+00:00"}
    assert sum(w["in_baseline"] for w in status["windows"]) == 10
    first_flag = min(f["window"]["start"] for f in status["flags"] if f["mode"] == 1)
    drop = T0 + timedelta(days=7 * DROP_WEEK)
    assert first_flag == drop.isoformat()  # mode 1's drop, flagged in its first week
    for args, says in [
        (["--baseline-since", "2025-12-22"], "give both --baseline-since and --baseline-until"),
        (["--baseline-since", "2026-03-02", "--baseline-until", "2025-12-22"],
         "--baseline-until (2025-12-22) must be after --baseline-since (2026-03-02)"),
        (["--baseline-since", "2025-12-22", "--baseline-until", "2026-03-02",
          "--baseline-windows", "3"], "give either --baseline-windows or a baseline period"),
        (["--baseline-since", "March", "--baseline-until", "2026-03-02"],
         "--baseline-since must be an ISO 8601 date or time"),
    ]:
        bad = run_cli("bridge", "status", "Millbrook", "--db", year_db, *args)
        assert bad.code == 2 and says in bad.err, bad.err
