"""Is a file plainly *not* an acceleration recording? (for files found by walking a folder)

A folder of phone recordings often holds other files beside them: notes, a README, the step
counter's own log. :func:`not_a_recording` looks at the first bytes of such a file (the
same :data:`~pedsense.recordings.tabular.HEAD_BYTES` the readers sniff) and returns why it is
plainly no recording, or ``None`` when it may be one. The rule is deliberately narrow, so
that a *broken* recording (cut off, NaNs, a clock that goes backwards, only a header) is
never taken for something else; the reader's own error then stands. It says "not a
recording" only for text that is

1. **no table of numbers at all**: no line of the head is a row of numbers (a line is a row
   when, split at ``,``, ``;``, tabs or blanks, it has at least two fields, one of them a
   number, NaN/inf or a date/time, and at least half of them such values or empty), e.g.
   prose notes; or
2. **a table of whole-number flags or counts only**: every value after the time column (the
   first column, or the one a header names ``time``) in every row of the head is written as
   a whole number (no decimal mark, no exponent), each such column holds only 0 and 1 or only
   goes up, and at least one value is not 0; e.g. a step counter's event log
   (``timestamp,1,0``). A phone accelerometer writes decimals; a column that is all zeros or
   constant is left to the reader.

In either case no line of the head (a ``#`` comment included) may name an acceleration
column (``ax``, ``acc_z``, ``Acceleration x (m/s^2)``, ``vertical``, a pedsense or Sensor
Logger header ...): a file that does, and fails to read, is a broken recording. Empty files,
binary data, JSON and zip archives are never called "not a recording" either: they are left
to the readers; but for the JSON sidecar ``pedsense simulate`` writes beside its CSVs (an object
with ``scenario`` and ``truth``, within the head), which is skipped.

``pedsense ingest`` (:func:`pedsense.crowd.pipeline.process_recording`) asks this only of a
file it found by walking a folder or zip and that failed to read: a file that reads is a
recording, and a file the user names is always read and its error reported.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from pedsense.errors import RecordingError
from pedsense.recordings.tabular import HEAD_BYTES, decode_head, is_number, sniff, split_fields

_SEPARATORS = (",", ";", "\t", r"\s+")
_HEADER_SEPARATORS = (",", ";", "\t")
_NONFINITE = {"nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity", "+infinity",
              "-infinity"}
#: A date or a time of day written with digits (``2024-01-01T10:00:00.1Z``, ``10:00:00``).
_DATETIME = re.compile(r"^\d{1,4}[-/:]\d[\dT:.,+\-/ Z]*$")
_WHOLE = re.compile(r"^[+-]?\d+$")


def _value_like(token: str) -> bool:
    t = token.strip()
    return is_number(t) or t.lower() in _NONFINITE or bool(_DATETIME.match(t))


def _is_row(line: str) -> bool:
    """A line that is a row of a numeric table under one of the usual separators."""
    for sep in _SEPARATORS:
        fields = split_fields(line, sep)
        if len(fields) < 2:
            continue
        values = sum(1 for f in fields if _value_like(f))
        empty = sum(1 for f in fields if not f)
        if values >= 1 and 2 * (values + empty) >= len(fields):
            return True
    return False


def _names_acceleration(line: str) -> bool:
    """A line with a field named like an acceleration column (or a known recording header)."""
    from pedsense.recordings.generic_csv import _AXIS_NAME, _VERTICAL_NAME, _norm
    from pedsense.recordings.pedsense_csv import looks_like_pedsense_csv
    from pedsense.recordings.phyphox import looks_like_phyphox_header
    from pedsense.recordings.sensor_logger import looks_like_sensor_logger_header

    if looks_like_pedsense_csv(line):
        return True
    for sep in _HEADER_SEPARATORS:
        fields = split_fields(line, sep)
        if len(fields) < 2:
            continue
        if looks_like_phyphox_header(fields) or looks_like_sensor_logger_header(fields):
            return True
        for f in fields:
            n = _norm(f)
            if n and (_AXIS_NAME.match(n) or _VERTICAL_NAME.search(n) or n.startswith("accel")
                      or "acceleration" in n or "gravity" in n):
                return True
    return False


def _head_lines(raw: bytes, cut: bool, name: str) -> list[str]:
    """The non-blank lines of the head (comments included), without a last partial line."""
    text = decode_head(raw, name)
    lines = text.splitlines()
    if cut and lines:
        lines = lines[:-1]  # the head ends inside a line
    return [ln for ln in lines if ln.strip()]


def _flags_or_counts(lines: list[str], name: str) -> int | None:
    """Number of whole-number flag/count columns after the time column, or ``None`` when a
    value is not such (a decimal, text, a column that neither is 0/1 nor goes up)."""
    from pedsense.recordings.generic_csv import _TIME_NAME

    try:
        dialect = sniff("\n".join(lines) + "\n", name)
    except RecordingError:
        return None
    header = dialect.header  # (comment lines were dropped already)
    body = lines[1:] if header is not None else lines
    if len(body) < 2:
        return None
    t_idx = 0
    if header is not None:
        t_idx = next((i for i, h in enumerate(header) if _TIME_NAME.search(h.lower())), 0)
    columns: dict[int, list[int]] = {}
    for line in body:
        for j, tok in enumerate(split_fields(line, dialect.sep)):
            if j == t_idx or not tok:
                continue
            if not _WHOLE.match(tok):
                return None
            columns.setdefault(j, []).append(int(tok))
    if not columns or not any(v for col in columns.values() for v in col):
        return None
    for col in columns.values():
        flags = set(col) <= {0, 1}
        counts = col[-1] > col[0] and all(b >= a for a, b in zip(col, col[1:], strict=False))
        if not (flags or counts):
            return None
    return len(columns)


#: Why ``pedsense simulate``'s JSON sidecar, found by walking a folder, is skipped.
SIMULATION_SIDECAR = ("the JSON sidecar of a pedsense simulation (its scenario and truth), read "
                      "with the recordings beside it")


def _simulation_sidecar(raw: bytes) -> bool:
    import json

    from pedsense.recordings.pedsense_csv import is_simulation_sidecar

    try:
        return is_simulation_sidecar(json.loads(raw.decode("utf-8-sig")))
    except (UnicodeError, ValueError, RecursionError):
        return False


def not_a_recording(source: str | os.PathLike[str] | bytes, name: str | None = None) -> str | None:
    """Why ``source`` (a file's path or its bytes) is plainly no acceleration recording, or
    ``None`` when it may be one (see the module docstring for the rule).

    Only the first :data:`~pedsense.recordings.tabular.HEAD_BYTES` bytes are looked at. Never
    raises for bad content: what cannot be judged is ``None`` (left to the readers).
    """
    if isinstance(source, bytes | bytearray | memoryview):
        data = bytes(source[: HEAD_BYTES + 1])
        label = name or "data"
    else:
        p = Path(source)
        label = name or str(p)
        try:
            if not p.is_file():
                return None
            with open(p, "rb") as fh:
                data = fh.read(HEAD_BYTES + 1)
        except OSError:
            return None
    cut = len(data) > HEAD_BYTES
    raw = data[:HEAD_BYTES]
    if raw.lstrip()[:1] == b"{" and not cut and _simulation_sidecar(raw):
        return SIMULATION_SIDECAR
    if raw[:4] == b"PK\x03\x04" or raw.lstrip()[:1] in (b"[", b"{"):
        return None  # a zip or JSON: the readers judge those
    try:
        every = _head_lines(raw, cut, label)
    except RecordingError:
        return None  # empty or binary: the reader's error stands
    if not every:
        return None
    comments = [ln.lstrip().lstrip("#") for ln in every if ln.lstrip().startswith("#")]
    lines = [ln for ln in every if not ln.lstrip().startswith("#")]
    rows = [_is_row(ln) for ln in lines]
    words = comments + [ln for ln, row in zip(lines, rows, strict=True) if not row]
    if any(_names_acceleration(ln) for ln in words):
        return None  # a header (or a comment) naming acceleration: a recording's
    if not any(rows):
        return "no table of numbers in it (text, such as notes or a README)"
    n = _flags_or_counts(lines, label)
    if n is not None:
        cols = "1 column" if n == 1 else f"{n} columns"
        return (f"no acceleration column: after the time column only whole-number flags (0/1) "
                f"or counts that only go up ({cols}), e.g. a step counter's log")
    return None
