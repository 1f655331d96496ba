"""Generic accelerometer CSV: a time column plus one vertical column or three axes.

With or without a header row; time in s, ms, us or ns (or ISO 8601 timestamps);
acceleration in m/s^2 or g, with or without gravity. The Oxford step-counter
files (no header, nanosecond clock, extra integer columns) are of this kind.

Column roles are found from the header names when there is one, else by
position: the first column is time and the first three non-integer columns
after it are the axes (integer columns such as accuracy flags or step counts
are skipped). With a header, a column whose name says it is something else
(a position, force, displacement, velocity, gyro ..., or a unit such as ``_m``
or ``_N``: :func:`column_role`) is never taken as an acceleration: three axis
names, one vertical name, or the one column named as an acceleration (the
bridge station of a ``pedsense simulate --details`` file) are used, by
position only when no name says anything, and otherwise the file is refused
naming the columns. ``column`` overrides: a name or 1-based index of one
vertical column, or three comma-separated names/indices for the axes.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from pedsense.errors import Message, Parameter, RecordingError
from pedsense.recordings.assemble import build_recording
from pedsense.recordings.plausibility import MAX_SAMPLE_RATE_HZ, MIN_SAMPLE_RATE_HZ
from pedsense.recordings.recording import Recording
from pedsense.recordings.tabular import Dialect, numeric_column, read_table, text_cells

_UNIT_IN_NAME = re.compile(r"[\(\[]\s*([^\)\]]*)\s*[\)\]]")
_TIME_NAME = re.compile(
    r"(^|[^a-z])(time|timestamp|t|seconds_elapsed|elapsed|date|datetime|ts)($|[^a-z])"
)
_AXIS_NAME = re.compile(
    r"^(?:(?:lin(?:ear)?|user|total)?(?:a|acc|accel|acceleration|accelerometer|linearacceleration)?)?([xyz])(?:acc|accel|acceleration|axis)?$"
)
_VERTICAL_NAME = re.compile(r"vert|^(a|acc|accel|acceleration|az_up|up)$")

#: Words in a column name that say it holds something other than the phone's acceleration,
#: whatever else the name says (``angular_acceleration``, ``acc_accuracy``).
_NOT_ACCEL_WORD = re.compile(
    r"position|displacement|disp(?![a-z])|velocity|speed|force|pressure|temperature|gyro|"
    r"rotation|angular|magnet|angle|heading|orientation|quaternion|roll|pitch|yaw|latitude|"
    r"longitude|altitude|distance|jerk|accuracy|step|count|battery|humidity|voltage|label|"
    r"index|temp(?![a-z])"
)
#: Words that say "not the acceleration" only when nothing says acceleration
#: (``gravity_x`` is the gravity stream; ``accelerationIncludingGravity_x`` is acceleration).
_WEAK_NOT_ACCEL_WORD = re.compile(r"gravity")
#: An acceleration in a column name: ``acc``, ``accel``, ``acceleration``, ``accelerometer``
#: (not ``accuracy`` or ``accumulated``).
_ACCEL_WORD = re.compile(r"acc(?!ur|um)")
#: Units (spaces removed, lower case) that are an acceleration's ...
_ACCEL_UNITS = frozenset({"g", "gs", "g0", "m/s^2", "m/s²", "m/s2", "mps2", "ms2", "ms^-2",
                          "ms-2", "m·s⁻²", "ms⁻²", "m/s/s"})
#: ... and units that are not: length, force, speed, angle, rate, field, pressure, time ...
_NOT_ACCEL_UNITS = frozenset({
    "m", "mm", "cm", "km", "n", "kn", "mps", "m/s", "km/h", "kmh", "kph", "mph", "deg",
    "degrees", "°", "rad", "rad/s", "rads", "dps", "deg/s", "°/s", "ut", "µt", "μt", "pa",
    "hpa", "kpa", "mbar", "bar", "°c", "degc", "k", "%", "lux", "lx", "db", "s", "ms", "us",
    "µs", "μs", "ns", "sec", "hz", "v",
})


#: Plausible phone sample steps (s): 5 kHz down to 5 Hz.
_STEP_RANGE_S = (1.0 / MAX_SAMPLE_RATE_HZ, 1.0 / MIN_SAMPLE_RATE_HZ)
_TIME_SCALES = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}


def _norm(name: str) -> str:
    base = _UNIT_IN_NAME.sub(" ", name).lower()
    return re.sub(r"[^a-z]", "", base)


def _unit_of(name: str) -> str | None:
    """The unit written in a column name (``"(m/s^2)"``, ``"[g]"``, ``"_ms"`` ...), lowercased."""
    m = _UNIT_IN_NAME.search(name)
    if m:
        return m.group(1).strip().lower()
    low = name.lower()
    for suffix in ("_ns", "_us", "_ms", "_s", "_g", "_mps2", "_ms2"):
        if low.endswith(suffix):
            return suffix[1:]
    return None


def _name_unit(name: str) -> str | None:
    """The unit a column name states: in brackets (``x (m/s^2)``), else its last ``_`` or space
    separated part if that is a unit :data:`_ACCEL_UNITS` or :data:`_NOT_ACCEL_UNITS` know
    (``force_N``, ``displacement_m``, ``acc_mps2``), lower case, spaces removed."""
    m = _UNIT_IN_NAME.search(name)
    if m:
        return m.group(1).replace(" ", "").lower()
    last = re.split(r"[_\s]+", name.strip())[-1].lower() if re.search(r"[_\s]", name.strip()) \
        else ""
    return last if last in _ACCEL_UNITS or last in _NOT_ACCEL_UNITS else None


def column_role(name: str) -> str:
    """What a header name says its column holds: ``"acceleration"``, ``"other"`` or
    ``"unnamed"`` (nothing either way: ``value``, ``col3``, an empty name).

    ``other``: a word for another quantity (:data:`_NOT_ACCEL_WORD`: position, displacement,
    velocity, force, gyro, angle, accuracy, step ...), or a unit that is no acceleration's
    (``_m``, ``_N``, ``(deg)``, ``(s)``, ...), or (when nothing says acceleration) ``gravity``
    or a time name. ``acceleration``: an acceleration unit (``m/s^2``, ``_mps2``, ``(g)``), the
    word (``acc``, ``accel``, ``acceleration``), or an axis or vertical name (``ax``, ``x``,
    ``vertical``, ...).
    """
    low = _UNIT_IN_NAME.sub(" ", name).lower()
    unit = _name_unit(name)
    if _NOT_ACCEL_WORD.search(low):
        return "other"
    if unit in _ACCEL_UNITS or _ACCEL_WORD.search(low):
        return "acceleration"
    if unit in _NOT_ACCEL_UNITS:
        return "other"
    norm = _norm(name)
    if _AXIS_NAME.match(norm) or _VERTICAL_NAME.search(norm):
        return "acceleration"
    if _WEAK_NOT_ACCEL_WORD.search(low) or _TIME_NAME.search(low):
        return "other"
    return "unnamed"


#: Of :data:`_ACCEL_UNITS`, those in standard gravities.
_G_UNITS = frozenset({"g", "gs", "g0"})


def acceleration_unit_kind(unit: str) -> str | None:
    """``"g"`` or ``"mps2"`` for an acceleration unit as written (``m/s^2``, ``m/s²``,
    ``g`` ...; spaces and case ignored), ``None`` for anything else (``m``, ``m/s``, ``µT``)."""
    u = unit.replace(" ", "").lower()
    if u not in _ACCEL_UNITS:
        return None
    return "g" if u in _G_UNITS else "mps2"


def accel_units(names: list[str]) -> str | None:
    """``"g"``, ``"mps2"`` or ``None`` from the unit part of acceleration column names."""
    for n in names:
        u = _unit_of(n)
        if u is None:
            continue
        kind = acceleration_unit_kind(u)
        if kind is not None:
            return kind
    return None


def _guess_time_unit(rel: np.ndarray, steps: np.ndarray, source: str) -> str:
    """The time unit of a column that does not say: the one giving a phone rate.

    A guess is only accepted when it also gives a record long enough to analyse
    (:data:`~pedsense.recordings.plausibility.MIN_DURATION_S`): 600 rows one
    unit apart would otherwise be read as 0.6 s at 1000 Hz (ms) although they
    may well be 10 minutes at 1 Hz (s).
    """
    from pedsense.recordings.plausibility import MIN_DURATION_S

    ask = "write the unit in the time column's name, e.g. 'time (s)' or 'time (ms)'"
    if steps.size == 0:
        raise RecordingError(f"{source}: time column does not advance")
    step = float(np.median(steps))
    unit = next(
        (u for u, sc in _TIME_SCALES.items() if _STEP_RANGE_S[0] <= step * sc <= _STEP_RANGE_S[1]),
        None,
    )
    if unit is None:
        raise RecordingError(
            f"{source}: cannot tell the time unit (median step {step:.4g} in file units "
            f"is no phone rate in s, ms, us or ns); {ask}"
        )
    span = float(np.nanmax(rel) - np.nanmin(rel)) * _TIME_SCALES[unit]
    if span < MIN_DURATION_S:
        raise RecordingError(
            f"{source}: time unit not given; the median step {step:.4g} would mean {unit} "
            f"({1.0 / (step * _TIME_SCALES[unit]):.4g} Hz), but then the record lasts only "
            f"{span:.3g} s, too short to analyse; {ask}"
        )
    return unit


def time_to_seconds(
    col: np.ndarray, name: str | None, source: str
) -> tuple[np.ndarray, dict[str, Any]]:
    """Convert a raw time column to seconds from its first sample; report unit and absolute start.

    Integer clocks are differenced in ``int64`` first, so nanosecond epochs keep
    their precision. The unit comes from the column name when it says, else from
    the median step (phone rates lie between 5 Hz and 5 kHz, and the four
    candidate units give non-overlapping step ranges).
    """
    info: dict[str, Any] = {}
    if col.dtype == object:
        import pandas as pd

        try:
            ts = pd.to_datetime(pd.Series(col), utc=True, format="ISO8601")
        except (ValueError, TypeError, OverflowError) as exc:
            raise RecordingError(
                f"{source}: time column is neither numbers nor ISO timestamps"
            ) from exc
        if ts.isna().any():
            raise RecordingError(f"{source}: time column has empty or unreadable timestamps")
        ns = np.asarray(ts.dt.as_unit("ns").astype("int64").to_numpy(), dtype=np.int64)
        info["time_unit"] = "ISO 8601"
        info["start_time_utc"] = ts.iloc[0].isoformat()
        return (ns - ns[0]).astype(float) * 1e-9, info
    unit = None
    if name:
        u = _unit_of(name)
        low = name.lower()
        if u in _TIME_SCALES:
            unit = u
        elif u in ("µs", "μs"):
            unit = "us"
        elif "nano" in low:
            unit = "ns"
        elif "milli" in low:
            unit = "ms"
        elif u in ("sec", "secs", "seconds"):
            unit = "s"
        elif u is None and (last := re.split(r"[\s_]+", low.strip())[-1]) in _TIME_SCALES:
            unit = last  # "Time since start in ms" (AndroSensor)
    if np.issubdtype(col.dtype, np.integer):
        rel = (col - col[0]).astype(float)
    else:
        c = np.asarray(col, float)
        first = c[np.isfinite(c)][0] if np.any(np.isfinite(c)) else 0.0
        rel = c - first
    d = np.diff(rel)
    d = d[np.isfinite(d) & (d > 0)]
    info["time_unit_from"] = "column name"
    if unit is None:
        unit = _guess_time_unit(rel, d, source)
        info["time_unit_from"] = "median step"
    scale = _TIME_SCALES[unit]
    info["time_unit"] = unit
    first_raw = float(col[0]) if np.size(col) else 0.0
    if np.isfinite(first_raw) and first_raw * scale > 9.0e8:  # after 1998: an epoch, not uptime
        import datetime as _dt

        try:
            start = _dt.datetime.fromtimestamp(first_raw * scale, tz=_dt.UTC)
            info["start_time_utc"] = start.isoformat()
        except (OverflowError, OSError, ValueError):
            pass
    return rel * scale, info


def _is_integer_column(c: np.ndarray) -> bool:
    if c.dtype == object:
        return False
    if np.issubdtype(c.dtype, np.integer):
        return True
    f = c[np.isfinite(c)]
    return f.size > 0 and bool(np.all(f == np.round(f)))


def _is_counter(c: np.ndarray) -> bool:
    """Whole numbers that never decrease and do change: a step count or sample index."""
    if not _is_integer_column(c):
        return False
    f = np.asarray(c, float)
    f = f[np.isfinite(f)]
    return f.size > 1 and f[-1] > f[0] and bool(np.all(np.diff(f) >= 0))


def _resolve(spec: str, names: list[str] | None, n_cols: int, source: str) -> int:
    spec = spec.strip()
    if names is not None:
        for i, n in enumerate(names):
            if n.strip().lower() == spec.lower():
                return i
    if spec.isdigit() and 1 <= int(spec) <= n_cols:
        return int(spec) - 1
    known = ", ".join(_label(names, i) for i in range(len(names))) if names \
        else f"columns 1..{n_cols}"
    raise RecordingError(f"{source}: no column {spec!r} (available: {known})")


#: How the messages name :func:`read_recording`'s parameter that picks the columns.
_COLUMN = Parameter("column")

#: How a caller that has no ``column=`` to pass, reading each file as it is
#: (:func:`pedsense.crowd.ingest_paths`; ``pedsense simulate --gait-baseline``), words the
#: advice to choose a column (``choose with column=``, ``choose others with column=``;
#: :meth:`pedsense.errors.Message.worded`): the header names this reader takes for the
#: acceleration without being told (:func:`_named_columns`: one vertical name, or three axes).
BY_HEADER: dict[str, str] = {"column": "a header naming it 'vertical', or three axes x, y and z"}


def choose_columns(
    cols: list[np.ndarray], names: list[str] | None, column: str | None, source: str,
    notes: list[str] | None = None,
) -> tuple[int, list[int]]:
    """Pick the time column and the acceleration column(s): returns ``(time, [v] or [x, y, z])``.

    With a header, by the names (:func:`column_role`); a choice that leaves out columns named
    as something else is explained in ``notes`` (when given).
    """
    n = len(cols)
    if n < 2:
        raise RecordingError(
            f"{source}: needs a time column and at least one acceleration column, found {n} column(s)"
        )
    t_idx = 0
    if names is not None:
        # the name without its unit: a magnetometer's "(µT)" holds no time "t"
        t_idx = next((i for i, nm in enumerate(names)
                      if _TIME_NAME.search(_UNIT_IN_NAME.sub(" ", nm).lower())), -1)
        if t_idx < 0:
            first = _norm(names[0])
            if _AXIS_NAME.match(first) or _VERTICAL_NAME.search(first):
                raise RecordingError(
                    f"{source}: no time column found (columns: "
                    f"{', '.join(_label(names, i) for i in range(len(names)))[:80]}); "
                    "the table needs one, e.g. 'time (s)'"
                )
            t_idx = 0  # an unnamed or oddly named first column is the clock
    if column is not None:
        parts = [p for p in column.split(",") if p.strip()]
        if len(parts) not in (1, 3):
            raise RecordingError(Message(
                f"{source}: ", _COLUMN, f" takes one vertical column or three axes, got {column!r}"
            ))
        chosen = [_resolve(p, names, n, source) for p in parts]
        for i in chosen:
            label = f"column {i + 1}" + (f" ({names[i]})" if names and names[i].strip() else "")
            if i == t_idx:
                raise RecordingError(
                    f"{source}: {label} is the time column, not an acceleration; columns are "
                    "numbered from 1 counting the time column"
                )
            if _is_counter(cols[i]):
                raise RecordingError(
                    f"{source}: {label} is a count (whole numbers that only go up, e.g. steps), "
                    "not an acceleration"
                )
        return t_idx, chosen
    others = [i for i in range(n) if i != t_idx]
    numeric = [i for i in others if cols[i].dtype != object]
    if names is not None:
        return t_idx, _named_columns(cols, names, numeric, source, notes)
    return t_idx, _positional_columns(cols, numeric, None, source)


def _positional_columns(
    cols: list[np.ndarray], numeric: list[int], names: list[str] | None, source: str
) -> list[int]:
    """By position: the first three adjacent non-integer columns, else (among all numeric
    ones) the first three, else the only one."""
    floats = [i for i in numeric if not _is_integer_column(cols[i])]
    for pool in (floats, numeric):
        for k in range(len(pool) - 2):
            trio = pool[k : k + 3]
            if trio[2] - trio[0] == 2 or pool is numeric:
                return trio
    if len(numeric) == 1:
        return numeric
    if not numeric:
        raise RecordingError(f"{source}: no numeric acceleration column")
    listed = _listing(names, numeric) if names else f"{len(numeric)} columns"
    raise RecordingError(Message(
        f"{source}: cannot tell which column is the acceleration ({listed}); choose with ",
        _COLUMN,
    ))


def _label(names: list[str], i: int) -> str:
    """Column ``i``'s name, or ``column N`` (its 1-based position, counting the time column,
    as ``column=`` takes it) where the header leaves it empty."""
    return names[i] if names[i].strip() else f"column {i + 1}"


def _listing(names: list[str], idx: list[int], most: int = 8) -> str:
    """The columns ``idx`` by name (:func:`_label`), the first ``most`` of them."""
    shown = ", ".join(_label(names, i) for i in idx[:most])
    return shown + (f" and {len(idx) - most} more" if len(idx) > most else "")


def _named_columns(
    cols: list[np.ndarray], names: list[str], numeric: list[int], source: str,
    notes: list[str] | None,
) -> list[int]:
    """The acceleration column(s) of a table with a header, from the names (see
    :func:`column_role`): three axes, one vertical, the one column named as an acceleration,
    or (when no name says anything) by position. A column whose name says it is something
    else (a position, a force, a displacement ...) is never taken."""
    roles = {i: column_role(names[i]) for i in numeric}
    usable = [i for i in numeric if roles[i] != "other"]
    excluded = [i for i in numeric if roles[i] == "other"]

    def note_left_out(chosen: list[int], why: str) -> None:
        rest = [i for i in numeric if i not in chosen]
        if notes is not None and rest:
            notes.append(Message(
                f"read {_listing(names, chosen)} as the {why}; left out: "
                f"{_listing(names, rest)} (choose others with ", _COLUMN, ")"
            ))

    axes: dict[str, int] = {}
    for i in usable:
        m = _AXIS_NAME.match(_norm(names[i]))
        if m and m.group(1) not in axes:
            axes[m.group(1)] = i
    if len(axes) == 3:
        chosen = [axes["x"], axes["y"], axes["z"]]
        if excluded:
            note_left_out(chosen, "x, y, z acceleration")
        return chosen
    vert = [i for i in usable if _VERTICAL_NAME.search(_norm(names[i]))]
    if len(vert) == 1 and not axes:
        if excluded:
            note_left_out(vert, "vertical acceleration")
        return vert
    named = [i for i in usable if roles[i] == "acceleration"]
    if len(named) == 1:
        note_left_out(named, "vertical acceleration (one axis: the only column named as an "
                      "acceleration)")
        return named
    if len(named) == 3 and not axes and named[2] - named[0] == 2:
        note_left_out(named, "x, y, z acceleration (the three columns named as "
                      "accelerations, in file order)")
        return named
    if not numeric:
        raise RecordingError(f"{source}: no numeric acceleration column")
    if not named and usable and all(_is_integer_column(cols[i]) for i in excluded):
        # no name says anything (but for whole-number columns, accuracy flags or step counts,
        # which the positional rule skips anyway): by position, among the unnamed columns
        chosen = _positional_columns(cols, usable, names, source)
        if excluded:
            note_left_out(chosen, "acceleration (by position: no column is named as one)")
        return chosen
    unnamed = [i for i in usable if roles[i] == "unnamed"]
    parts = ([f"{len(named)} are named as one ({_listing(names, named)})"] if named
             else ["none is named as one"])
    if unnamed and named:
        parts.append(f"names that say nothing: {_listing(names, unnamed, 5)}")
    elif unnamed:
        parts[0] += (f" ({_listing(names, unnamed, 5)} "
                     f"{'says' if len(unnamed) == 1 else 'say'} nothing)")
    if excluded:
        parts.append(f"not an acceleration by name: {_listing(names, excluded, 5)}")
    raise RecordingError(Message(
        f"{source}: cannot tell which column is the acceleration: {'; '.join(parts)}; "
        "choose with ", _COLUMN,
    ))


def _refuse_stray_text(cols: list[np.ndarray], names: list[str] | None, source: str) -> None:
    """A column of numbers with a few text cells (at most 10 %) is damaged: name the first one.

    Columns that are mostly text (labels, ISO timestamps) are left alone.
    """
    for j, c in enumerate(cols):
        if c.dtype != object:
            continue
        bad = text_cells(c)
        filled = sum(1 for v in c if str(v).strip())
        if 0 < bad.sum() <= 0.1 * filled:
            numeric_column(c, source, names[j] if names else str(j + 1))


def read_generic_table(
    cols: list[np.ndarray],
    names: list[str] | None,
    source: str,
    column: str | None = None,
    extra_metadata: dict[str, Any] | None = None,
    reader: str = "csv",
) -> Recording:
    """Turn parsed columns of a generic table into a :class:`Recording`."""
    _refuse_stray_text(cols, names, source)
    notes: list[str] = list((extra_metadata or {}).get("notes", []))
    t_idx, acc_idx = choose_columns(cols, names, column, source, notes)
    for i in acc_idx:
        if cols[i].dtype == object:
            label = _label(names, i) if names else f"column {i + 1}"
            raise RecordingError(f"{source}: {label} is not numeric")
    t_s, tinfo = time_to_seconds(cols[t_idx], names[t_idx] if names else None, source)
    acc = np.column_stack([np.asarray(cols[i], float) for i in acc_idx])
    units = accel_units([names[i] for i in acc_idx]) if names else None
    kind = "vertical" if len(acc_idx) == 1 else "linear"
    if names and len(acc_idx) == 3 and any("lin" in names[i].lower() for i in acc_idx):
        kind = "linear"
    meta: dict[str, Any] = {"format": reader, "device": None}
    meta.update(tinfo)
    meta["columns"] = {
        "time": names[t_idx] if names else t_idx + 1,
        "acceleration": [names[i] if names else i + 1 for i in acc_idx],
    }
    if extra_metadata:
        meta.update(extra_metadata)
    if notes:
        meta["notes"] = notes
    return build_recording(
        t_s,
        acc[:, 0] if kind == "vertical" else acc,
        source=source,
        kind=kind,  # a "linear" stream carrying gravity is promoted to "total"
        metadata=meta,
        units=units,
        drop_negative_times=False,
        reader=reader,
    )


def read_generic_csv(
    source: Any, dialect: Dialect, label: str, column: str | None = None
) -> Recording:
    """Read a generic CSV (path or file-like) whose dialect has been sniffed."""
    n_cols = len(dialect.header) if dialect.header is not None else None
    notes: list[str] = []
    cols = read_table(source, dialect, label, n_columns=n_cols, notes=notes)
    names = list(dialect.header) if dialect.header is not None else None
    if names is not None and len(names) != len(cols):
        names = None
    return read_generic_table(cols, names, label, column,
                              extra_metadata={"notes": notes} if notes else None)
