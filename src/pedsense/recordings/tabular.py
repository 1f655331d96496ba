"""Low-level text-table handling shared by the readers: sniffing and fast numeric parsing.

Phone apps write CSV with ``,``, ``;`` or tab separators, a decimal point or a
decimal comma, with or without a header row. These helpers guess the dialect
from the first lines and parse the body with pandas' C parser (fast enough for
a one-hour 400 Hz file). Every failure becomes a :class:`RecordingError` that
names the file.
"""

from __future__ import annotations

import io
import os
import re
import warnings
from dataclasses import dataclass
from pathlib import PurePath
from typing import IO

import numpy as np

from pedsense.errors import RecordingError

#: Bytes read to sniff a file's dialect.
HEAD_BYTES = 65536


class TableShapeError(RecordingError):
    """The parser's complaint about a text table's shape (ragged rows, a column of numbers and
    text, unparsable): what a text file that is no table at all also gets, so a caller may say
    what the file plainly is instead (:func:`pedsense.recordings.probe.not_a_recording`)."""

_CONTROL_BYTES = bytes(c for c in range(32) if c not in (9, 10, 13))
_NUMBER = re.compile(r"^[+-]?(\d+([.,]\d*)?|[.,]\d+)([eE][+-]?\d+)?$")


@dataclass(frozen=True)
class Dialect:
    """How a text table is written.

    Attributes
    ----------
    sep
        Field separator (``","``, ``";"``, ``"\\t"``, or ``r"\\s+"`` for whitespace).
    decimal
        Decimal mark (``"."`` or ``","``).
    header
        Column names from the header row, or ``None`` when the file has none.
    skip_rows
        Lines before the first data row (comments, header).
    """

    sep: str
    decimal: str
    header: tuple[str, ...] | None
    skip_rows: int


def _utf16_without_bom(raw: bytes) -> bool:
    """Text in UTF-16 without a byte-order mark: every other byte of the first ones is 0 and
    the rest printable ASCII (binary numbers have zeros too, but not only text between)."""
    head = raw[:512]
    head = head[: len(head) // 2 * 2]
    if len(head) < 8:
        return False
    for zeros, chars in ((head[1::2], head[0::2]), (head[0::2], head[1::2])):
        if zeros.count(0) == len(zeros) and all(c in (9, 10, 13) or 32 <= c < 127
                                                 for c in chars):
            return True
    return False


def decode_head(raw: bytes, name: str) -> str:
    """Decode the first bytes of a file as text, refusing binary data and empty files."""
    if not raw.strip():
        raise RecordingError(f"{name}: file is empty")
    if raw[:2] == b"\x1f\x8b":
        raise RecordingError(
            f"{name}: gzip-compressed data, not a text table; decompress it first (gunzip)"
        )
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff") or _utf16_without_bom(raw):
        raise RecordingError(
            f"{name}: UTF-16 text (what Excel's 'Unicode Text' writes), not UTF-8; save it "
            "again as UTF-8 (Excel: 'CSV UTF-8')"
        )
    if b"\x00" in raw:
        raise RecordingError(f"{name}: binary data, not a text table")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        # A cut in the middle of a multi-byte character at the end of the head is fine.
        if exc.start >= len(raw) - 4:
            text = raw[: exc.start].decode("utf-8-sig")
        else:
            try:
                text = raw.decode("cp1252")
            except UnicodeDecodeError:
                raise RecordingError(f"{name}: binary data, not a text table") from exc
    control = len(raw) - len(raw.translate(None, _CONTROL_BYTES))
    if control > max(2, len(raw) // 100):
        raise RecordingError(f"{name}: binary data, not a text table")
    return text


def starts_like_json(raw: bytes) -> bool:
    """True when the first bytes of a file (after a UTF-8 byte-order mark and white space) open a
    JSON array or object: how a JSON export is told from a table, whatever its file name."""
    return raw.removeprefix(b"\xef\xbb\xbf").lstrip()[:1] in (b"[", b"{")


def is_xlsx_zip(path: str | os.PathLike) -> bool:
    """True for an Excel workbook (an xlsx is a zip holding ``xl/workbook.xml``), whatever its
    file name."""
    import zipfile

    try:
        with zipfile.ZipFile(path) as zf:
            return "xl/workbook.xml" in zf.namelist()
    except (OSError, zipfile.BadZipFile, ValueError):
        return False


def split_fields(line: str, sep: str) -> list[str]:
    """Split one line into unquoted, stripped fields."""
    parts = line.split() if sep == r"\s+" else line.split(sep)
    return [p.strip().strip('"').strip("'").strip() for p in parts]


def is_number(token: str) -> bool:
    """True for tokens like ``1``, ``-2.5``, ``5.834833311E-3`` or ``5,8E-3``."""
    return bool(_NUMBER.match(token.strip()))


def _data_lines(text: str, max_lines: int = 50) -> list[str]:
    lines = text.splitlines()
    if len(lines) > 1 and not text.endswith(("\n", "\r")):
        lines = lines[:-1]  # the head may end in the middle of a line
    out = [ln for ln in lines if ln.strip()]
    return out[:max_lines]


def sniff(text: str, name: str) -> Dialect:
    """Guess separator, decimal mark and header from the first lines of a table."""
    lines = _data_lines(text)
    skip = 0
    while skip < len(lines) and lines[skip].lstrip().startswith("#"):
        skip += 1
    body = lines[skip:]
    if not body:
        raise RecordingError(f"{name}: no data rows")
    sample = body[1:] if len(body) > 1 else body
    sep = None
    for cand in ("\t", ";", ","):
        counts = {ln.count(cand) for ln in sample}
        if len(counts) == 1 and min(counts) >= 1:
            sep = cand
            break
    if sep is None:
        sep = r"\s+" if all(len(ln.split()) >= 2 for ln in sample) else ","
    first = split_fields(body[0], sep)
    header: tuple[str, ...] | None = None
    if len(body) > 1:
        # A header is a first line with words where the next line has numbers
        # (ISO timestamps in both lines are data, not a header).
        second = split_fields(body[1], sep)
        if (
            any(
                not is_number(a) and a != "" and (j >= len(second) or is_number(second[j]))
                for j, a in enumerate(first)
            )
            or all(not is_number(a) for a in first if a)
            and len(first) != len(second)
        ):
            header = tuple(first)
    elif not all(is_number(tok) or tok == "" for tok in first):
        header = tuple(first)
    data = body[1:] if header is not None else body
    decimal = "."
    if sep != ",":
        toks = [t for ln in data[:20] for t in split_fields(ln, sep)]
        if any("," in t for t in toks if is_number(t)) and not any(
            "." in t for t in toks if is_number(t)
        ):
            decimal = ","
    return Dialect(sep=sep, decimal=decimal, header=header, skip_rows=skip + (header is not None))


@dataclass(frozen=True)
class CutLine:
    """A last line without a line ending: the file may have been cut off while it was written.

    Attributes
    ----------
    offset
        Byte offset where the line starts (the table is read up to there).
    text
        The line itself (decoded, stripped).
    """

    offset: int
    text: str


_EOL = (b"\n", b"\r")


#: Longest stretch read back from the end to find the last two lines (a longer line is no row).
_TAIL_LIMIT = 1 << 22


def _last_eol(buf: bytes) -> int:
    return max(buf.rfind(b"\n"), buf.rfind(b"\r"))


def _tail(fh: IO[bytes], size: int) -> tuple[int, bytes, bytes | None] | None:
    """Where the last line starts, that line, and the last non-blank line before it.

    Read backwards from the end of a seekable file; ``None`` when the last line is longer
    than :data:`_TAIL_LIMIT`, and ``None`` for the line before when that is.
    """
    lo, buf = size, b""
    while True:
        new_lo = max(0, lo - (1 << 16))
        fh.seek(new_lo)
        buf = fh.read(lo - new_lo) + buf
        lo = new_lo
        k = _last_eol(buf)
        if k < 0:
            if lo == 0:
                return 0, buf, b""
            if len(buf) > _TAIL_LIMIT:
                return None
            continue
        start = lo + k + 1
        before = buf[: k + 1].rstrip(b" \t\r\n")  # blank lines above do not count
        j = _last_eol(before)
        if j >= 0 or lo == 0:
            return start, buf[k + 1 :], before[j + 1 :]
        if len(buf) > 2 * _TAIL_LIMIT:
            return start, buf[k + 1 :], None


def unterminated_last_line(
    source: str | os.PathLike | bytes, dialect: Dialect, name: str
) -> CutLine | None:
    """The last line of a table when it has no line ending, as a row to drop; else ``None``.

    A writer that was interrupted (a full disk, an app killed, a copy or download cut
    short, ``head -c``) leaves a last line without its line ending, and that line may
    end in the middle of a number (``1.908025`` of ``1.908025909e-02``): it cannot be
    told from a whole row, so it is not used. Only a line that could be the start of a
    row is dropped: one with more fields than the row above it is no row of the table,
    and raises :class:`RecordingError`. A whitespace-only last line, a file of one line
    or a last line that is still part of the header give ``None``.
    """
    if isinstance(source, (bytes, bytearray, memoryview)):
        raw = memoryview(source).cast("B")
        if not raw or raw[-1] in (10, 13):
            return None
        tail = _tail(io.BytesIO(raw), len(raw))  # a copy only for a file that was cut
        head = raw[: min(tail[0], HEAD_BYTES)].tobytes() if tail else b""
    else:
        with open(source, "rb") as fh:
            size = fh.seek(0, os.SEEK_END)
            if size == 0:
                return None
            fh.seek(size - 1)
            if fh.read(1) in _EOL:
                return None
            tail = _tail(fh, size)
            fh.seek(0)
            head = fh.read(min(tail[0], HEAD_BYTES)) if tail else b""
    if tail is None:
        return None  # a last "line" this long is no row: the parser says what is wrong
    start, last, prev = tail
    text = last.decode("utf-8", errors="replace").strip()
    if start == 0 or not text:
        return None
    lines_before = max(head.count(b"\n"), head.count(b"\r"))
    if start <= len(head) and lines_before <= dialect.skip_rows - 1:
        return None  # the last line is the header (or a comment above it)
    if prev:  # (unknown when the line above is very long, or only blank lines are above)
        fields = len(split_fields(text, dialect.sep))
        above = len(split_fields(prev.decode("utf-8", errors="replace").strip(), dialect.sep))
        if fields > above:
            raise RecordingError(
                f"{name}: the last line has no line ending and {fields} fields where the row "
                f"above has {above} ({text[:40]!r}): it is no row of the table; the file is "
                "damaged"
            )
    return CutLine(offset=start, text=text)


def cut_line_note(cut: CutLine, name: str) -> str:
    """The note a reader keeps for a dropped :class:`CutLine` (``metadata["notes"]``)."""
    file = PurePath(name).name or name
    return (f"the last line of {file} has no line ending, so the file may have been cut off "
            f"while it was written: that line ({cut.text[:40]!r}) was dropped")


class _Prefix(io.RawIOBase):
    """The first ``limit`` bytes of a file, as a readable stream."""

    def __init__(self, path: str | os.PathLike, limit: int) -> None:
        super().__init__()
        self._fh = open(path, "rb")  # noqa: SIM115 - closed by close()
        self._left = limit

    def readable(self) -> bool:
        return True

    def readinto(self, b) -> int:  # noqa: ANN001 - a writable buffer
        n = min(len(b), self._left)
        if n <= 0:
            return 0
        got = self._fh.readinto(memoryview(b)[:n]) or 0
        self._left -= got
        return got

    def close(self) -> None:
        self._fh.close()
        super().close()


def read_table(
    source: str | IO[bytes],
    dialect: Dialect,
    name: str,
    n_columns: int | None = None,
    notes: list[str] | None = None,
) -> list[np.ndarray]:
    """Parse the data rows of a table into one array per column.

    Integer columns stay ``int64`` (so nanosecond clocks keep their precision),
    numeric columns become ``float64``; a column that is not numeric is returned
    as an array of strings (ISO timestamps are parsed later). Blank lines are
    skipped. A last line without a line ending may have been cut off while the
    file was written (:func:`unterminated_last_line`): it is dropped, and a note
    saying so is appended to ``notes`` (the reader's ``metadata["notes"]``).
    """
    import pandas as pd

    if isinstance(source, (bytes, bytearray)):
        source = io.BytesIO(source)
    elif not isinstance(source, (str, os.PathLike, io.BytesIO)):
        source = io.BytesIO(source.read())
    whole = source
    cut = unterminated_last_line(
        source.getbuffer() if isinstance(source, io.BytesIO) else source, dialect, name
    )
    if cut is not None:
        if notes is not None:
            notes.append(cut_line_note(cut, name))
        if isinstance(source, io.BytesIO):
            source = io.BytesIO(source.getbuffer()[: cut.offset].tobytes())
        else:
            source = io.BufferedReader(_Prefix(source, cut.offset), 1 << 20)
    n = n_columns
    if n is None:
        n = len(dialect.header) if dialect.header is not None else None
    try:
        with warnings.catch_warnings():
            # pandas warns (and drops data) when rows are longer than the header: refuse instead.
            warnings.simplefilter("error", pd.errors.ParserWarning)
            warnings.simplefilter("error", pd.errors.DtypeWarning)
            frame = pd.read_csv(
                source,
                sep=dialect.sep,
                decimal=dialect.decimal,
                header=None,
                skiprows=dialect.skip_rows,
                names=list(range(n)) if n else None,
                index_col=False,
                skip_blank_lines=True,
                quotechar='"',
                comment=None,
                engine="c",
                encoding="utf-8-sig",
                encoding_errors="replace",
                on_bad_lines="error",
                low_memory=False,
            )
    except pd.errors.EmptyDataError as exc:
        raise RecordingError(f"{name}: no data rows") from exc
    except pd.errors.ParserWarning as exc:
        fields = _header_fields(whole, dialect)
        if dialect.header is not None and fields is not None and fields > len(dialect.header):
            # the header line did not fit in the head it was sniffed from
            raise RecordingError(
                f"{name}: the header line is longer than {HEAD_BYTES // 1024} KiB ({fields} "
                "columns): too many columns for a recording"
            ) from exc
        raise TableShapeError(f"{name}: rows have more fields than the header") from exc
    except pd.errors.DtypeWarning as exc:
        raise TableShapeError(f"{name}: a column mixes numbers and text") from exc
    except (pd.errors.ParserError, ValueError, UnicodeError, OverflowError) as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise TableShapeError(f"{name}: cannot parse the table ({msg[:120]})") from exc
    if frame.shape[0] == 0:
        raise RecordingError(f"{name}: no data rows")
    cols: list[np.ndarray] = []
    for j in range(frame.shape[1]):
        s = frame.iloc[:, j]
        if s.dtype.kind in "iu":
            cols.append(s.to_numpy(dtype=np.int64))
        elif s.dtype.kind in "fb":
            cols.append(s.to_numpy(dtype=float))
        else:
            num = pd.to_numeric(
                s.astype(str).str.replace(",", ".", regex=False) if dialect.decimal == "," else s,
                errors="coerce",
            )
            raw = s.to_numpy(dtype=object)
            blank = np.array(
                [
                    v is None
                    or (isinstance(v, float) and np.isnan(v))
                    or (isinstance(v, str) and not v.strip())
                    for v in raw
                ]
            )
            if np.all(num.notna().to_numpy() | blank):
                cols.append(num.to_numpy(dtype=float))
            else:
                cols.append(
                    np.array(
                        [("" if b else str(v)) for v, b in zip(raw, blank, strict=True)],
                        dtype=object,
                    )
                )
    return cols


#: Longest header line :func:`_header_fields` reads (bytes).
_HEADER_LINE_LIMIT = 1 << 26


def _header_fields(source: str | os.PathLike | io.BytesIO, dialect: Dialect) -> int | None:
    """Fields of the header line of ``source`` (its first line that is neither blank nor a
    ``#`` comment), counted in full; ``None`` when it cannot be read or is longer than
    :data:`_HEADER_LINE_LIMIT`."""
    try:
        fh = (io.BytesIO(source.getbuffer()) if isinstance(source, io.BytesIO)
              else open(source, "rb"))  # noqa: SIM115 - closed below
    except OSError:
        return None
    with fh:
        while True:
            line = fh.readline(_HEADER_LINE_LIMIT + 1)
            if not line or len(line) > _HEADER_LINE_LIMIT:
                return None
            text = line.decode("utf-8", errors="replace").lstrip("\ufeff")
            if text.strip() and not text.lstrip().startswith("#"):
                return len(split_fields(text.strip(), dialect.sep))


def _parse_cells(col: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Floats of a text column (decimal comma accepted) and a mask of its blank cells."""
    import pandas as pd

    text = pd.Series(col, dtype=object).astype(str).str.strip()
    blank = (text == "").to_numpy()
    num = pd.to_numeric(text.str.replace(",", ".", regex=False), errors="coerce")
    return num.to_numpy(dtype=float), blank


def text_cells(col: np.ndarray) -> np.ndarray:
    """Mask of a column's cells that are neither blank nor numbers (``NaN`` counts as a number)."""
    if col.dtype != object:
        return np.zeros(len(col), bool)
    num, blank = _parse_cells(col)
    is_nan_text = np.array([str(v).strip().lower() == "nan" for v in col], bool)
    return np.isnan(num) & ~blank & ~is_nan_text


def numeric_column(col: np.ndarray, source: str, label: str) -> np.ndarray:
    """A column as floats, or a :class:`RecordingError` naming its first non-numeric cell."""
    if col.dtype != object:
        return np.asarray(col, float)
    bad = np.flatnonzero(text_cells(col))
    if bad.size:
        raise RecordingError(
            f"{source}: non-numeric value {str(col[bad[0]]).strip()[:40]!r} at data row "
            f"{bad[0] + 1} of column {label}"
        )
    num, blank = _parse_cells(col)
    num[blank] = np.nan
    return num
