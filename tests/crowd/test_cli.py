"""pedsense bridge add/list/status and pedsense ingest, end to end on a SQLite file."""

from __future__ import annotations

import json

from .conftest import write_variants


def test_bridge_ingest_status_roundtrip(tmp_path, run_cli, base_crowd, monkeypatch):
    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    db = f"sqlite:///{tmp_path / 'mon.db'}"
    recs = tmp_path / "recs"
    paths = write_variants(recs, base_crowd, 12)

    r = run_cli("bridge", "add", "Millbrook", "--span", "33", "--db", db, "--notes", "paper bridge")
    assert r.code == 0, r.err
    r = run_cli("bridge", "add", "Millbrook", "--span", "33", "--db", db)
    assert r.code == 2 and "already exists" in r.err and len(r.err.strip().splitlines()) == 1
    r = run_cli("bridge", "list", "--db", db, "--json")
    assert r.code == 0
    assert json.loads(r.out) == [{"name": "Millbrook", "span_m": 33.0, "notes": "paper bridge",
                                  "mass_per_length_kgm": None, "recordings": 0,
                                  "created_at": json.loads(r.out)[0]["created_at"]}]

    r = run_cli("ingest", recs, "--bridge", "Millbrook", "--db", db, "--workers", "2", "--quick")
    assert r.code == 0, r.err
    assert "12 stored, 0 already ingested, 0 failed" in r.out
    r = run_cli("ingest", paths[3], "--bridge", "Millbrook", "--db", db)
    assert r.code == 0, r.err
    assert "already ingested" in r.out and paths[3].name in r.out
    assert "0 stored, 1 already ingested" in r.out
    r = run_cli("ingest", recs, "--bridge", "Millbrook", "--db", db)  # ten named, the rest counted
    assert r.code == 0, r.err
    assert r.out.count("nothing to do") == 11 and r.out.count(": already ingested (recording") == 10
    assert "... and 2 more file(s) already ingested (nothing to do)" in r.out
    assert "0 stored, 12 already ingested" in r.out

    r = run_cli("bridge", "list", "--db", db)
    assert "Millbrook" in r.out and "12 recording(s)" in r.out

    png = tmp_path / "history.png"
    r = run_cli("bridge", "status", "Millbrook", "--db", db, "--json", "--window", "day",
                "--plot", png)
    assert r.code == 0, r.err
    st = json.loads(r.out)
    assert st["bridge"] == "Millbrook" and st["recordings"] == 12
    f = [m["frequency_hz"] for m in st["modes"]]
    assert f == sorted(f) and f
    for m in st["modes"]:
        assert m["ci_hz"][0] <= m["frequency_hz"] <= m["ci_hz"][1]
        assert isinstance(m["support"], int) and 2 <= m["support"] <= 12
    # the paper bridge's first mode (3.59 Hz empty, a little lower loaded) is found
    assert any(abs(x / 3.59 - 1) < 0.02 for x in f), f
    assert st["flags"] == []  # no window is compared (below), so none is flagged
    assert len(st["windows"]) == 4  # 12 recordings 6 h apart from 07:00 day 0 to 01:00 day 3
    assert png.stat().st_size > 1000

    r = run_cli("bridge", "status", "Millbrook", "--db", db)
    assert r.code == 0 and "mode 1:" in r.out
    # three recordings a day: the day windows are listed, not compared, and it says so (it
    # said "no flags: every mode within its baseline band")
    assert {c["status"] for w in st["windows"] for c in w["comparisons"]} == {"too few recordings"}
    r = run_cli("bridge", "status", "Millbrook", "--db", db, "--window", "day")
    assert r.code == 0, r.err
    assert "every mode within its baseline band" not in r.out
    assert "no flags where compared in 1 window(s) after the baseline; 1 of them not compared " \
           "(fewer than 5 recordings; --min-window-recordings)" in r.out, r.out
    r = run_cli("bridge", "status", "Millbrook", "--db", db, "--json", "--window", "day",
                "--min-window-recordings", "1")
    assert r.code == 0, r.err
    assert "too few recordings" not in {c["status"] for w in json.loads(r.out)["windows"]
                                        for c in w["comparisons"]}
    r = run_cli("bridge", "status", "Millbrook", "--db", db, "--min-window-recordings", "0")
    assert r.code == 2 and "--min-window-recordings must be at least 1" in r.err
    # sensors that add no mass: the symmetric estimator, same votes, other refinement
    r = run_cli("bridge", "status", "Millbrook", "--db", db, "--json", "--estimator", "trimmed-mean")
    assert r.code == 0, r.err
    sym = json.loads(r.out)
    assert [m["support"] for m in sym["modes"]] == [m["support"] for m in st["modes"]]
    assert st["modal_mass_kg"] is None and sym["modal_mass_kg"] is None

    # the paper bridge's deck, 224 kg/m: the one-sided likelihood uses the modal mass m L / 2
    r = run_cli("bridge", "set", "millbrook", "--mass-per-length", "224", "--db", db)
    assert r.code == 0, r.err
    assert "224 kg/m" in r.out and "modal mass 3696 kg" in r.out
    r = run_cli("bridge", "status", "Millbrook", "--db", db, "--json")
    known = json.loads(r.out)
    assert known["mass_per_length_kgm"] == 224.0 and known["modal_mass_kg"] == 3696.0
    assert [m["support"] for m in known["modes"]] == [m["support"] for m in st["modes"]]
    assert any(abs(m["frequency_hz"] / 3.59 - 1) < 0.02 for m in known["modes"])
    assert "modal mass 3696 kg" in run_cli("bridge", "status", "Millbrook", "--db", db).out
    r = run_cli("bridge", "status", "Millbrook", "--db", db, "--json", "--ignore-mass")
    assert json.loads(r.out)["modal_mass_kg"] is None
    assert json.loads(r.out)["modes"] == st["modes"]
    assert "224 kg/m" in run_cli("bridge", "list", "--db", db).out
    r = run_cli("bridge", "set", "Millbrook", "--unknown-mass", "--db", db)
    assert r.code == 0 and "unknown" in r.out
    assert json.loads(run_cli("bridge", "list", "--db", db, "--json").out)[0][
        "mass_per_length_kgm"] is None


def test_cli_errors_are_one_line_and_exit_2(tmp_path, run_cli, base_crowd, monkeypatch):
    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    db = f"sqlite:///{tmp_path / 'mon.db'}"
    write_variants(tmp_path / "recs", base_crowd, 2)
    assert run_cli("bridge", "add", "B", "--span", "20", "--db", db).code == 0
    unknown = "unknown bridge 'Unknown' (known: B); add it with: pedsense bridge add 'Unknown'"
    nothing = "nothing to change: give --mass-per-length, --unknown-mass, --span, --notes or --rename"
    one_of = "give either --mass-per-length KG/M or --unknown-mass, not both"
    cases = [
        (("ingest", tmp_path / "nope.csv", "--bridge", "B", "--db", db),
         f"{tmp_path / 'nope.csv'}: no such file or folder"),
        (("ingest", tmp_path / "recs", "--bridge", "Unknown", "--db", db), unknown),
        (("ingest", tmp_path / "recs", "--bridge", "B", "--db", db, "--activity", "flying"),
         "--activity must be standing, jumping, walking or deck, got 'flying'"),
        (("ingest", tmp_path / "recs", "--bridge", "B", "--db", db, "--workers", "0"),
         "--workers must be between 1 and"),
        (("bridge", "status", "Unknown", "--db", db), unknown),
        (("bridge", "status", "B", "--db", db, "--window", "fortnight"),
         "window must be 'day', 'week' or a number of days, got 'fortnight'"),
        (("bridge", "add", "C", "--span", "-3", "--db", db),
         "bridge span must be a positive number of metres, got -3.0"),
        (("bridge", "add", "C", "--span", "30", "--mass-per-length", "-400", "--db", db),
         "bridge mass per length must be a positive number of kg/m, got -400.0"),
        (("bridge", "add", "C", "--span", "30", "--mass-per-length", "nan", "--db", db),
         "bridge mass per length must be a positive number of kg/m, got nan"),
        (("bridge", "set", "B", "--db", db), nothing),
        (("bridge", "set", "B", "--mass-per-length", "300", "--unknown-mass", "--db", db), one_of),
        (("bridge", "set", "B", "--mass-per-length", "0", "--db", db),
         "bridge mass per length must be a positive number of kg/m, got 0.0"),
        (("bridge", "set", "Unknown", "--mass-per-length", "300", "--db", db), unknown),
        (("bridge", "set", "B", "--span", "0.5", "--db", db),
         "bridge span must be between 1 and 5000 m, got 0.5"),
        (("bridge", "set", "B", "--rename", " ", "--db", db),
         "bridge name must be a non-empty string"),
        (("bridge", "remove", "Unknown", "--db", db), unknown),
    ]
    for args, says in cases:
        r = run_cli(*args)
        assert r.code == 2, (args, r.out, r.err)
        assert len(r.err.strip().splitlines()) == 1, (args, r.err)
        assert says in r.err, (args, r.err)
    # nothing half-written: the failed ingests stored nothing
    r = run_cli("bridge", "list", "--db", db, "--json")
    assert [b["recordings"] for b in json.loads(r.out)] == [0]
    # a broken file among good ones: exit 2, nothing stored
    (tmp_path / "recs" / "broken.csv").write_text("time_s,x\n0,1\n")
    r = run_cli("ingest", tmp_path / "recs", "--bridge", "B", "--db", db)
    assert r.code == 2 and "nothing stored" in r.err and "broken.csv" in r.err, r.err
    assert json.loads(run_cli("bridge", "list", "--db", db, "--json").out)[0]["recordings"] == 0


def test_deck_sensors_end_to_end(tmp_path, run_cli, monkeypatch):
    """A phone lying on the deck: `simulate --details` writes the deck's response at a
    station, `identify --activity deck` reads it (its empty-bridge estimate is the identified
    value), and `ingest --activity deck` stores it as such; `bridge status` reads those
    records unbiased."""
    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    import numpy as np

    from pedsense.recordings.io import read_recording
    from pedsense.recordings.pedsense_csv import write_pedsense_csv

    scen = tmp_path / "deck.toml"
    scen.write_text(
        "[bridge]\nlength_m = 33.0\nflexural_rigidity_Nm2 = 1.389e9\nmass_per_length_kgm = 224.0\n"
        "damping_ratio = 0.005\n[ambient]\nforce_std_N = 1.0\nseed = 4\n"
        "[simulation]\nduration_s = 30.0\nsample_rate_hz = 100.0\nstations_m = [9.9]\n")
    details = tmp_path / "details.csv"
    assert run_cli("simulate", scen, "--details", details).code == 0
    col = "bridge_9.9m_acceleration_mps2"
    r = run_cli("identify", details, "--column", col, "--activity", "deck", "--json")
    assert r.code == 0, r.err
    d = json.loads(r.out)
    # the empty paper bridge's f_b1 from the 10-element Hermitian model with EI = 1.389e9
    # (GUIDE.md section 4; the paper prints 3.593). 3.568 Hz would be the coupled value with a
    # 60 kg person standing at 9.9 m, which a deck sensor does not carry. 0.3 % is about one
    # output-only variance floor sqrt(xi / (2 pi f T)) = 0.27 % of this 30 s, 0.5 %-damped
    # record, so it leans on the fixed seed (measured -0.03 %); a model with EI 1.3 % low
    # (f_b1 -0.65 %) identifies -0.43 % here and fails
    f1 = 3.5919
    assert abs(d["bridge_frequencies_hz"][0] / f1 - 1) < 0.003
    assert d["empty_bridge_frequencies_hz"] == d["bridge_frequencies_hz"]
    r = run_cli("identify", details, "--column", col, "--activity", "sitting")
    assert r.code == 2 and "deck" in r.err and len(r.err.strip().splitlines()) == 1
    # three deck records as pedsense CSVs, ingested as deck sensors
    rec = read_recording(details, column=col)
    recs = tmp_path / "recs"
    recs.mkdir()
    rng = np.random.default_rng(0)
    for i in range(3):
        a = rec.acceleration_mps2 + 0.02 * rec.acceleration_mps2.std() * rng.standard_normal(rec.n_samples)
        write_pedsense_csv(recs / f"deck-{i}.csv", rec.time_s, [a])
    db = f"sqlite:///{tmp_path / 'mon.db'}"
    assert run_cli("bridge", "add", "B", "--span", "33", "--db", db).code == 0
    r = run_cli("ingest", recs, "--bridge", "B", "--db", db, "--activity", "deck", "-q")
    assert r.code == 0, r.err
    from pedsense.store import Store

    with Store(db, create=False) as s:
        assert s.peaks_frame("B").recording_activity.tolist() == ["deck"] * 3
    # the same files declared standing, on a second bridge record: read as lowered by a
    # person's mass, their consensus comes out higher than the deck sensors' unbiased one
    assert run_cli("bridge", "add", "S", "--span", "33", "--db", db).code == 0
    assert run_cli("ingest", recs, "--bridge", "S", "--db", db, "--activity", "standing",
                   "-q").code == 0
    modes = {}
    for name in ("B", "S"):
        r = run_cli("bridge", "status", name, "--db", db, "--json")
        assert r.code == 0, r.err
        modes[name] = json.loads(r.out)["modes"][0]
    assert modes["B"]["support"] == 3 and abs(modes["B"]["frequency_hz"] / f1 - 1) < 0.01
    assert modes["S"]["frequency_hz"] > modes["B"]["frequency_hz"] * 1.003
