"""``pedsense sweep`` and ``pedsense reproduce`` from the command line; sweep expansion."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pedsense.errors import InputError
from pedsense.studies.sweep import parse_sweep, run_sweep

BASE = """
[bridge]
length_m = 33.0
[ambient]
seed = 2
[simulation]
duration_s = 12.0
[[pedestrians]]
activity = "standing"
mass_kg = 60
position_m = 9.9
"""


def _base() -> dict:
    import tomllib

    return tomllib.loads(BASE)


def _write(tmp_path: Path, sweep: str, name: str = "sweep.toml") -> Path:
    p = tmp_path / name
    p.write_text(BASE + "\n[sweep]\n" + sweep, encoding="utf-8")
    return p


# ------------------------------------------------------------------ expansion
def test_grid_is_a_cartesian_product():
    d = _base()
    d["sweep"] = {"grid": {"pedestrians.0.mass_kg": [40, 60, 80], "bridge.damping_ratio": [0, 0.01]}}
    spec = parse_sweep(d)
    assert len(spec.cases) == 6
    assert {(c["pedestrians.0.mass_kg"], c["bridge.damping_ratio"]) for c in spec.cases} == {
        (m, x) for m in (40, 60, 80) for x in (0, 0.01)}
    sc = spec.scenario_dict(5)
    assert sc["pedestrians"][0]["mass_kg"] == spec.cases[5]["pedestrians.0.mass_kg"]
    assert sc["bridge"]["damping_ratio"] == spec.cases[5]["bridge.damping_ratio"]


def test_random_draws_are_seeded_and_in_bounds():
    d = _base()
    d["sweep"] = {"random": {"bridge.flexural_rigidity_Nm2": {"uniform": [5e8, 3e9]},
                             "pedestrians.0.mass_kg": {"choice": [50, 70]}},
                  "draws": 25, "seed": 4}
    a, b = parse_sweep(d), parse_sweep(d)
    ei = [c["bridge.flexural_rigidity_Nm2"] for c in a.cases]
    assert len(ei) == 25 and ei == [c["bridge.flexural_rigidity_Nm2"] for c in b.cases]
    assert all(5e8 <= x <= 3e9 for x in ei) and len(set(ei)) == 25
    assert {c["pedestrians.0.mass_kg"] for c in a.cases} <= {50, 70}
    d["sweep"]["seed"] = 5
    assert [c["bridge.flexural_rigidity_Nm2"] for c in parse_sweep(d).cases] != ei


def test_grid_times_random():
    d = _base()
    d["sweep"] = {"grid": {"pedestrians.0.position_m": [6.6, 9.9]},
                  "random": {"ambient.seed": {"integers": [0, 1000]}}, "draws": 3}
    assert len(parse_sweep(d).cases) == 6


@pytest.mark.parametrize("sweep, key", [
    ({"grid": {"pedestrians.0.mass_kg": [5]}}, "pedestrians[0].mass_kg"),
    ({"grid": {"pedestrians.3.mass_kg": [60]}}, "pedestrians.3.mass_kg"),
    ({"grid": {"bridge.colour": ["red"]}}, "bridge.colour"),
    ({"grid": {"bridge.damping_ratio": []}}, "bridge.damping_ratio"),
    ({"grids": {"bridge.damping_ratio": [0]}}, "sweep.grids"),
    ({"random": {"bridge.damping_ratio": {"uniform": [0, 0.02]}}}, "sweep.draws"),
    ({"random": {"bridge.damping_ratio": {"gamma": [1, 2]}}, "draws": 2}, "bridge.damping_ratio"),
    ({}, "sweep"),
])
def test_bad_sweeps_name_the_key(sweep, key):
    d = _base()
    d["sweep"] = sweep
    with pytest.raises(InputError, match=key.replace(".", r"\.").replace("[", r"\[")):
        parse_sweep(d)


# ------------------------------------------------------------------ running
def test_sweep_runs_and_identifies_a_tiny_grid(tmp_path):
    d = _base()
    d["simulation"]["duration_s"] = 22.0
    d["pedestrians"][0] = {"activity": "jumping", "mass_kg": 60, "position_m": 9.9}
    d["sweep"] = {"grid": {"pedestrians.0.mass_kg": [40, 100]}}
    df = run_sweep(parse_sweep(d), workers=1)
    assert list(df["pedestrians.0.mass_kg"]) == [40, 100]
    for _, row in df.iterrows():
        # a jump rings f_b1: the paper method reads the coupled f_b1 within one FFT bin,
        # pedsense within 0.3 %
        assert abs(row["paper_method_f1_hz"] - row["coupled_f1_hz"]) <= row["resolution_hz"]
        assert abs(row["identified_f1_hz"] - row["coupled_f1_hz"]) <= 0.003 * row["coupled_f1_hz"]
    # a heavier pedestrian lowers the coupled first frequency
    assert df["coupled_f1_hz"].iloc[1] < df["coupled_f1_hz"].iloc[0]


def test_cli_sweep_writes_csv_and_parquet(tmp_path, run_cli):
    p = _write(tmp_path, 'grid = { "bridge.flexural_rigidity_Nm2" = [1.0e9, 2.0e9] }\n')
    res = run_cli("sweep", p, "--out", tmp_path / "r.csv", "--workers", "1")
    assert res.code == 0, res.err
    df = pd.read_csv(tmp_path / "r.csv")
    assert len(df) == 2 and "bridge.flexural_rigidity_Nm2" in df
    # f1 scales with sqrt(EI)
    assert df["true_f1_hz"].iloc[1] / df["true_f1_hz"].iloc[0] == pytest.approx(math.sqrt(2), rel=1e-6)
    res = run_cli("sweep", p, "--out", tmp_path / "r.parquet", "--workers", "2")
    assert res.code == 0, res.err
    dp = pd.read_parquet(tmp_path / "r.parquet")
    assert np.allclose(dp["true_f1_hz"], df["true_f1_hz"])
    assert np.allclose(dp["identified_f1_hz"], df["identified_f1_hz"], equal_nan=True)


def test_cli_bad_sweep_exits_2_naming_the_key(tmp_path, run_cli):
    p = _write(tmp_path, 'grid = { "pedestrians.0.mass_kilograms" = [60] }\n')
    res = run_cli("sweep", p)
    assert res.code == 2
    assert "mass_kilograms" in res.err and len(res.err.strip().splitlines()) == 1
    res = run_cli("sweep", tmp_path / "missing.toml")
    assert res.code == 2 and "no such sweep file" in res.err
    res = run_cli("sweep", p, "--out", tmp_path / "r.xlsx")
    assert res.code == 2 and "r.xlsx: results must be .csv or .parquet" in res.err, res.err
    assert not (tmp_path / "r.xlsx").exists()


# ------------------------------------------------------------------ reproduce
def test_cli_reproduce_table3_json_contract(run_cli):
    res = run_cli("reproduce", "table3", "--json")
    assert res.code == 0, res.err
    data = json.loads(res.out)
    assert list(data) == ["scenarios"]
    assert [s["name"] for s in data["scenarios"]] == ["standing", "jumping", "walking"]
    for s in data["scenarios"]:
        for key in ("paper_method_hz", "pedsense_hz", "true_hz"):
            assert len(s[key]) == 3
        assert all(isinstance(x, float) for x in s["true_hz"] + s["paper_method_hz"])
        assert isinstance(s["pedsense_hz"][0], float)
        assert all(x is None or isinstance(x, float) for x in s["pedsense_hz"])
        # checked against the model's truth, not against our own output
        for est, true in zip(s["paper_method_hz"], s["true_hz"], strict=True):
            assert abs(est - true) / true < 0.02
        assert abs(s["pedsense_hz"][0] - s["true_hz"][0]) / s["true_hz"][0] < 0.02


def test_cli_reproduce_one_figure(tmp_path, run_cli):
    res = run_cli("reproduce", "fig11", "--out", tmp_path)
    assert res.code == 0, res.err
    assert (tmp_path / "fig11.png").is_file() and (tmp_path / "fig11_force.csv").is_file()
    assert "fig11: 1/1 checks agree" in res.out, res.out
    assert "2.000, 4.000, 6.000 Hz" in res.out, res.out  # the pacing harmonics it found


@pytest.mark.parametrize("args, says", [
    (("reproduce", "fig6", "--out", "x"), "unknown study 'fig6'; choose from table3, fig4,"),
    (("reproduce", "fig4"), "give --out DIR"),
])
def test_cli_reproduce_bad_arguments_exit_2(args, says, run_cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = run_cli(*args)
    assert res.code == 2 and res.err.startswith("error:")
    assert says in res.err and res.err.strip().count("\n") == 0, res.err
    assert not list(tmp_path.iterdir())


def test_a_sweep_file_starting_with_a_byte_order_mark_is_read(tmp_path):
    from pedsense.studies.sweep import load_sweep

    plain = _write(tmp_path, "grid = { 'bridge.damping_ratio' = [0.0, 0.01] }\n")
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    assert load_sweep(bom).cases == load_sweep(plain).cases
