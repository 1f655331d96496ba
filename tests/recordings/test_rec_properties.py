"""Property tests: random and mutated files give a valid Recording or a RecordingError, nothing else."""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from recfixtures import generic_csv, phyphox_table, sensor_logger_files, sensor_logger_json, walk

from pedsense.errors import RecordingError
from pedsense.recordings import Recording, inspect_recording, read_recording
from pedsense.recordings.timing import regularise

#: More examples for a soak run: PEDSENSE_HYPOTHESIS_EXAMPLES=2000 (then random, not derandomized).
_N = int(os.environ.get("PEDSENSE_HYPOTHESIS_EXAMPLES", "60"))
SETTINGS = settings(
    max_examples=_N,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=_N <= 60,
)

# 10 s: long enough to analyse (plausibility.MIN_DURATION_S), so mutations can still succeed
_W = walk(duration_s=10, rate_hz=50.0)
SEEDS = {
    "generic.csv": generic_csv(_W, "ms", True).encode(),
    "noheader.csv": generic_csv(_W, "ns", False, "g").encode(),
    "phyphox.csv": phyphox_table(_W.time_s, _W.total_mps2, ";", ",").encode(),
    "TotalAcceleration.csv": sensor_logger_files(_W)["TotalAcceleration.csv"].encode(),
    "export.json": sensor_logger_json(walk(duration_s=10, rate_hz=25.0)).encode(),
}


@pytest.mark.parametrize("name, fmt, rate_hz", [
    ("generic.csv", "csv", 50.0), ("noheader.csv", "csv", 50.0), ("phyphox.csv", "phyphox", 50.0),
    ("TotalAcceleration.csv", "sensor-logger", 50.0), ("export.json", "sensor-logger", 25.0)])
def test_the_unmutated_seeds_read_as_their_walk(tmp_path, name, fmt, rate_hz):
    """The properties below pass on a RecordingError too: the files they mutate must read, as
    what they are, to the walk they were written from (else every example could fail alike)."""
    p = tmp_path / name
    p.write_bytes(SEEDS[name])
    rec = read_recording(p)
    assert rec.metadata["format"] == fmt
    assert rec.sample_rate_hz == pytest.approx(rate_hz, rel=1e-6)
    assert rec.duration_s == pytest.approx(10.0, abs=0.1)
    _check(p)
    w = _W if name != "export.json" else walk(duration_s=10, rate_hz=25.0)
    t0 = w.time_s[3] if name == "TotalAcceleration.csv" else w.time_s[0]  # 3 rows before 0
    truth = np.interp(rec.time_s, w.time_s - t0, w.vertical_mps2)
    err = np.sqrt(np.mean((rec.acceleration_mps2 - truth) ** 2) / np.mean(truth**2))
    assert err < 0.03, f"vertical off by {err:.1%}"


def _check(path: Path, fmt: str = "auto") -> None:
    try:
        rec = read_recording(path, format=fmt)
    except RecordingError as exc:
        msg = str(exc)
        assert "\n" not in msg.strip(), msg
        assert str(path) in msg or path.name in msg, msg
        return
    assert isinstance(rec, Recording)
    assert rec.n_samples >= 2
    assert np.all(np.isfinite(rec.acceleration_mps2))
    assert np.all(np.diff(rec.time_s) > 0)
    assert rec.sample_rate_hz > 0
    assert "vertical_method" in rec.metadata
    # the report is strict JSON: no Infinity or NaN
    json.dumps(inspect_recording(rec), allow_nan=False)


@SETTINGS
@given(
    data=st.binary(min_size=0, max_size=3000),
    suffix=st.sampled_from([".csv", ".json", ".zip", ".txt", ".xlsx"]),
)
def test_random_bytes(data, suffix):
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / f"random{suffix}"
        p.write_bytes(data)
        _check(p)


@st.composite
def mutations(draw):
    name = draw(st.sampled_from(sorted(SEEDS)))
    raw = bytearray(SEEDS[name])
    for _ in range(draw(st.integers(1, 6))):
        op = draw(
            st.sampled_from(
                ["flip", "insert", "delete", "truncate", "dup-line", "swap-lines", "junk-line"]
            )
        )
        if not raw:
            break
        i = draw(st.integers(0, len(raw) - 1))
        if op == "flip":
            raw[i] = draw(st.integers(0, 255))
        elif op == "insert":
            raw[i:i] = draw(st.binary(min_size=1, max_size=8))
        elif op == "delete":
            del raw[i : i + draw(st.integers(1, 40))]
        elif op == "truncate":
            del raw[i:]
        else:
            lines = bytes(raw).split(b"\n")
            j = draw(st.integers(0, len(lines) - 1))
            k = draw(st.integers(0, len(lines) - 1))
            if op == "dup-line":
                lines.insert(j, lines[k])
            elif op == "swap-lines":
                lines[j], lines[k] = lines[k], lines[j]
            else:
                lines.insert(
                    j,
                    draw(
                        st.sampled_from(
                            [b"nan,nan,nan,nan", b"", b"a,b,c", b"1e999,0,0,0", b"-1,0,0,0", b";;;"]
                        )
                    ),
                )
            raw = bytearray(b"\n".join(lines))
    return name, bytes(raw)


@SETTINGS
@given(case=mutations(), fmt=st.sampled_from(["auto", "auto", "csv", "phyphox", "sensor-logger"]))
def test_mutated_files(case, fmt):
    name, raw = case
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / name
        p.write_bytes(raw)
        _check(p, fmt)


@SETTINGS
@given(case=mutations())
def test_mutated_files_inside_zip(case):
    name, raw = case
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "export.zip"
        with zipfile.ZipFile(p, "w") as zf:
            zf.writestr(name, raw)
        _check(p)


@st.composite
def phone_clocks(draw):
    """A phone-like clock: a rate, jitter, gaps, swaps, repeats, NaNs, a rounded clock..."""
    n = draw(st.integers(0, 400))
    rate = draw(st.sampled_from([20.0, 50.0, 100.0, 200.0, 400.0]))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    steps = (1 + draw(st.sampled_from([0.0, 0.001, 0.05, 0.4])) * rng.uniform(-1, 1, n)) / rate
    t = np.cumsum(steps) + draw(st.floats(-5, 5))
    for _ in range(draw(st.integers(0, 4))):
        if n < 2:
            break
        i = int(rng.integers(0, n - 1))
        op = draw(st.sampled_from(["gap", "swap", "dup", "nan", "round", "back"]))
        if op == "gap":
            t[i:] += draw(st.floats(0.0, 30.0))
        elif op == "swap":
            t[[i, i + 1]] = t[[i + 1, i]]
        elif op == "dup":
            t[i + 1] = t[i]
        elif op == "nan":
            t[i] = np.nan
        elif op == "round":
            t = np.round(t, 1)
        else:
            t[i:] -= draw(st.floats(0.0, 10.0))
    return t


@SETTINGS
@given(
    t=st.one_of(
        st.lists(
            st.one_of(st.floats(-1e3, 1e6), st.just(float("nan")), st.just(float("inf"))),
            min_size=0,
            max_size=300,
        ).map(lambda x: np.asarray(x, float)),
        phone_clocks(),
    ),
    seed=st.integers(0, 2**16),
)
def test_regularise_random_clocks(t, seed):
    rng = np.random.default_rng(seed)
    t = np.asarray(t, float)
    v = rng.standard_normal((t.size, 3))
    try:
        r = regularise(t, v, "random.csv")
    except RecordingError as exc:
        assert str(exc).startswith("random.csv: ")
        return
    assert r.time_s.size == r.values.shape[0] >= 2
    assert np.all(np.diff(r.time_s) > 0)
    assert np.all(np.isfinite(r.values))
    d = np.diff(r.time_s)
    inner = d[d <= 2.0 / r.sample_rate_hz]
    if inner.size and r.timing["resampled"]:
        np.testing.assert_allclose(inner, 1 / r.sample_rate_hz, rtol=1e-6)
