"""``Identification.from_dict`` reads back the JSON of ``to_dict`` / ``pedsense identify --json``.

Real data: Oxford step-counter DataSet (Oxford-step-counter/DataSet on GitHub), CC BY 4.0.
"""

from __future__ import annotations

import copy
import json
import math

import pytest

from pedsense.crowd import CROWD_IDENTIFY_OPTIONS, consensus_from_identifications, peak_records
from pedsense.crowd.synthetic import simulate_crowd
from pedsense.errors import InputError
from pedsense.recordings.pedsense_csv import write_pedsense_csv
from pedsense.signal import BridgeMode, Identification, Peak, identify
from pedsense.signal.types import IDENTIFICATION_KEYS, MODE_KEYS, PEAK_KEYS

BRIDGE = {"length_m": 33.0, "flexural_rigidity_Nm2": 1.389e9, "mass_per_length_kgm": 224.0,
          "elements": 10, "damping_ratio": 0.01}


@pytest.fixture(scope="module")
def crowd():
    """16 simulated crossings (walkers, standing and jumping people) and their identifications:
    blind with the crowd's options, and with the simulation's hints (empty-bridge frequencies)."""
    pairs = simulate_crowd(BRIDGE, 16, 7)
    blind = [identify(r, use_metadata=False, **CROWD_IDENTIFY_OPTIONS) for _, r in pairs]
    hinted = [identify(r, span_m=33.0, bridge_mass_per_length_kgm=224.0) for _, r in pairs]
    return pairs, blind, hinted


def _through_json(ident: Identification) -> Identification:
    return Identification.from_dict(json.loads(json.dumps(ident.to_dict())))


def test_round_trip_of_real_identifications(crowd):
    _, blind, hinted = crowd
    for ident in blind + hinted:
        back = _through_json(ident)
        assert back.to_dict() == ident.to_dict()
        assert back == ident                     # every field but the spectrum and its floor
        assert back.spectrum is None and back.noise_floor is None
        assert back.walker_record == ident.walker_record
    # the crossings cover what the JSON can hold
    every = blind + hinted
    assert {m.source for i in every for m in i.modes} >= {"peak", "response-fit", "hump-pair"}
    assert {p.label for i in every for p in i.peaks} >= {"bridge", "pacing", "hump", "unknown"}
    assert any(i.pacing_hz is not None for i in every) and any(i.pacing_hz is None for i in every)
    assert any(i.empty_bridge_frequencies_hz for i in hinted)
    assert any(m.empty_bridge_uncertainty_hz is not None for i in hinted for m in i.modes)
    assert any(i.regressed_pacing_hz for i in every) and any(i.activity for i in hinted)
    assert all(i.activity is None for i in blind)


def test_the_crowd_takes_rebuilt_identifications(crowd):
    pairs, blind, _ = crowd
    back = [_through_json(i) for i in blind]
    for a, b in zip(blind, back, strict=True):
        assert peak_records(b) == peak_records(a)
        assert peak_records(b, 16) == peak_records(a, 16)
    original = consensus_from_identifications(blind)
    rebuilt = consensus_from_identifications(back)
    assert original.modes, "the crowd found no mode: the comparison would be empty"
    assert rebuilt.to_dict() == original.to_dict()
    acts = [d["pedestrians"][0]["activity"] for d, _ in pairs]
    assert (consensus_from_identifications(back, acts).to_dict()
            == consensus_from_identifications(blind, acts).to_dict())


def test_round_trip_of_the_command_line_json(run_cli, tmp_path, crowd, recordings_dir):
    """What `pedsense identify --json` prints (reader notes first) reads back unchanged: a
    simulated standing record with its sidecar's hints, and a real walk (Oxford data set)."""
    pairs, _, _ = crowd
    d, rec = next(p for p in pairs if p[0]["pedestrians"][0]["activity"] == "standing")
    path = tmp_path / "standing.csv"
    ped = d["pedestrians"][0]
    write_pedsense_csv(path, rec.time_s, [rec.acceleration_mps2], {
        "bridge": {"length_m": 33.0, "mass_per_length_kgm": 224.0},
        "pedestrians": [{"activity": "standing", "pedestrian_mass_kg": ped["mass_kg"],
                         "position_m": ped["position_m"]}]})
    oxford = (recordings_dir / "oxford-step-counter" / "validation"
              / "user1_hand_1506421989895.csv")
    for f, extra in ((path, []), (oxford, ["--activity", "walking"])):
        r = run_cli("identify", f, "--json", *extra)
        assert r.code == 0, r.err
        doc = json.loads(r.out)
        back = Identification.from_dict(doc, source=f.name)
        assert back.to_dict() == doc
        assert json.dumps(back.to_dict(), indent=2) == r.out.strip()
    assert back.pacing_hz is not None and back.activity == "walking"  # the real walk


def test_peaks_and_modes_keep_their_nan_fields():
    p = Peak(frequency_hz=3.6, amplitude=1e-3, snr=12.0)     # uncertainty etc. unknown: NaN
    back = Peak.from_dict(json.loads(json.dumps(p.to_dict())))
    assert math.isnan(back.uncertainty_hz) and math.isnan(back.prominence_db)
    assert json.dumps(back.to_dict()) == json.dumps(p.to_dict())
    m = BridgeMode(3.6, float("nan"), 12.0, "peak")
    assert json.dumps(BridgeMode.from_dict(m.to_dict()).to_dict()) == json.dumps(m.to_dict())
    ident = Identification((3.6,), None, 0.05, (p,), modes=(m,))   # band_hz NaN by default
    back_i = _through_json(ident)
    assert json.dumps(back_i.to_dict()) == json.dumps(ident.to_dict())
    assert math.isnan(back_i.band_hz[0]) and math.isnan(back_i.modes[0].uncertainty_hz)


def _doc(crowd) -> dict:
    """A JSON dict with modes, peaks with harmonics, pacing and empty-bridge frequencies."""
    _, _, hinted = crowd
    ident = next(i for i in hinted if i.pacing_hz is not None and 1 <= len(i.modes) <= 3
                 and i.empty_bridge_frequencies_hz)
    return json.loads(json.dumps(ident.to_dict()))


def _set(doc: dict, path: tuple, value) -> dict:
    d = copy.deepcopy(doc)
    target = d
    for k in path[:-1]:
        target = target[k]
    if value is _DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return d


_DELETE = object()
NAN = float("nan")

MALFORMED = [
    (("resolution_hz",), _DELETE, "identification: resolution_hz: missing key"),
    (("peaks", 0, "snr"), _DELETE, "identification: peaks[0].snr: missing key"),
    (("modes", 0, "source"), _DELETE, "identification: modes[0].source: missing key"),
    (("bridge_frequency_hz",), [3.6],
     "identification: bridge_frequency_hz: unknown key; did you mean bridge_frequencies_hz?"),
    (("peaks", 1, "snr"), "high", "identification: peaks[1].snr: expected a number, got 'high'"),
    (("peaks", 1, "snr"), True, "identification: peaks[1].snr: expected a number, got True"),
    (("resolution_hz",), None, "identification: resolution_hz: expected a number, got null"),
    (("pacing_hz",), NAN, "identification: pacing_hz: NaN is not allowed here"),
    (("bridge_frequencies_hz", 0), NAN,
     "identification: bridge_frequencies_hz[0]: NaN is not allowed here"),
    (("peaks", 0, "frequency_hz"), NAN, "identification: peaks[0].frequency_hz: NaN is not allowed"),
    (("modes", 0, "snr"), NAN, "identification: modes[0].snr: NaN is not allowed here"),
    (("resolution_hz",), float("inf"), "identification: resolution_hz: must be finite, got inf"),
    (("resolution_hz",), 0.0, "identification: resolution_hz: must be > 0, got 0.0"),
    (("peaks", 0, "label"), "mode",
     "identification: peaks[0].label: must be one of bridge, pacing, hump, pedestrian, unknown, "
     "got 'mode'"),
    (("modes", 0, "source"), "fft", "identification: modes[0].source: must be one of peak, "),
    (("modes", 0, "noise_p_value"), 2.0, "identification: modes[0].noise_p_value: must be <= 1"),
    (("peaks", 0, "harmonic"), 1.5,
     "identification: peaks[0].harmonic: expected null or a whole number >= 0, got 1.5"),
    (("peaks", 0, "harmonic"), -1,
     "identification: peaks[0].harmonic: expected null or a whole number >= 0, got -1"),
    (("activity",), "running",
     "identification: activity: must be one of standing, jumping, walking, deck, got 'running'"),
    (("notes",), ["fine", 3], "identification: notes[1]: expected a string, got 3"),
    (("notes",), "fine", "identification: notes: expected a list, got 'fine'"),
    (("band_hz",), [1.0], "identification: band_hz: expected 2 entries, got 1"),
    (("band_hz",), [45.0, 1.0], "identification: band_hz: [lo, hi] needs lo < hi"),
    (("analysed_s",), [5.0, 1.0], "identification: analysed_s: [first, last] needs first <= last"),
    (("peaks", 0), [1, 2], "identification: peaks[0]: expected a JSON object (a dict), got a list"),
    (("empty_bridge_frequencies_hz",), [3.6, 14.4, 32.4, 57.6],
     "identification: empty_bridge_frequencies_hz: expected "),
    (("empty_bridge_frequencies_hz", 0), NAN,
     "identification: empty_bridge_frequencies_hz[0]: NaN is not allowed here"),
]


@pytest.mark.parametrize(("path", "value", "message"), MALFORMED,
                         ids=[m[2].split(": ")[1] + f" {i}" for i, m in enumerate(MALFORMED)])
def test_malformed_json_is_one_line_naming_the_key(crowd, path, value, message):
    doc = _set(_doc(crowd), path, value)
    with pytest.raises(InputError) as exc:
        Identification.from_dict(doc)
    text = str(exc.value)
    assert text.startswith(message), text
    assert "\n" not in text


def test_inconsistent_modes_and_frequencies_are_refused(crowd):
    doc = _doc(crowd)
    assert len(doc["modes"]) >= 1 and len(doc["peaks"]) >= 2
    n = len(doc["modes"])
    with pytest.raises(InputError, match=rf"^identification: modes: expected {n - 1} entries, "
                                         rf"got {n}$"):
        Identification.from_dict(_set(doc, ("bridge_frequencies_hz",),
                                      doc["bridge_frequencies_hz"][1:]))
    moved = _set(doc, ("modes", 0, "frequency_hz"), doc["modes"][0]["frequency_hz"] * 1.01)
    with pytest.raises(InputError, match=r"^identification: modes\[0\].frequency_hz: .* differs "
                                         r"from bridge_frequencies_hz\[0\]"):
        Identification.from_dict(moved)
    if n >= 2:
        swapped = _set(doc, ("bridge_frequencies_hz",), doc["bridge_frequencies_hz"][::-1])
        with pytest.raises(InputError, match=r"bridge_frequencies_hz\[1\]: must be ascending"):
            Identification.from_dict(swapped)


def test_not_a_dict_and_the_source_name():
    with pytest.raises(InputError, match=r"^identification: expected a JSON object \(a dict\), "
                                         r"got a list$"):
        Identification.from_dict([])  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"^run-7\.json: pacing_hz: missing key$"):
        Identification.from_dict({k: None for k in IDENTIFICATION_KEYS if k != "pacing_hz"},
                                 source="run-7.json")
    with pytest.raises(InputError, match=r"^peak: snr: missing key$"):
        Peak.from_dict({k: 1.0 for k in PEAK_KEYS if k != "snr"})
    with pytest.raises(InputError, match=r"^mode: frequency_hz: must be > 0, got -1.0$"):
        BridgeMode.from_dict({**{k: None for k in MODE_KEYS}, "frequency_hz": -1.0})


def test_integers_are_numbers_and_lists_may_be_tuples(crowd):
    doc = _doc(crowd)
    doc["resolution_hz"] = 1  # a JSON written by another tool: 1 instead of 1.0
    doc["band_hz"] = (1, 45)
    back = Identification.from_dict(doc)
    assert back.resolution_hz == 1.0 and isinstance(back.resolution_hz, float)
    assert back.band_hz == (1.0, 45.0)
