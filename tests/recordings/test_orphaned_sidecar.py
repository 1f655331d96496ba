"""A pedsense CSV re-saved by a spreadsheet (``;`` and decimal commas) is read as a generic
CSV, rightly; its sidecar's hints are then not used, and a note now says so (found by the
phone-variants review, 2026-12-22)."""

from __future__ import annotations

import json

import numpy as np

from pedsense.recordings import read_recording
from pedsense.recordings.pedsense_csv import write_pedsense_csv


def _resaved(tmp_path, side: dict):
    t = np.arange(0, 20, 0.01)
    a = 0.02 * np.sin(2 * np.pi * 3.6 * t)
    p = tmp_path / "walk.csv"
    write_pedsense_csv(p, t, [a], side)
    lines = p.read_text().splitlines()
    p.write_text("\n".join([lines[0].replace(",", ";")]
                           + [x.replace(",", ";").replace(".", ",") for x in lines[1:]]) + "\n")
    return p


def test_resaved_pedsense_csv_says_its_sidecar_is_not_used(tmp_path):
    p = _resaved(tmp_path, {"pedestrians": [{"activity": "standing", "pedestrian_mass_kg": 70.0}]})
    rec = read_recording(p)
    assert rec.metadata["format"] != "pedsense-csv"
    (note,) = [n for n in rec.metadata.get("notes", []) if "sidecar" in n]
    assert note.startswith("walk.json beside it is a pedsense sidecar, but walk.csv is not in "
                           "pedsense's CSV format")
    assert "activity" not in rec.metadata or rec.metadata["activity"] is None


def test_an_unrelated_json_beside_a_csv_is_no_sidecar(tmp_path):
    p = _resaved(tmp_path, {})
    p.with_suffix(".json").write_text(json.dumps({"app": "notes", "text": "windy"}))
    rec = read_recording(p)
    assert not [n for n in rec.metadata.get("notes", []) if "sidecar" in n]
