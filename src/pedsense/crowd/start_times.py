"""Where a stored recording's start time came from, and a zip member's own modification time.

``pedsense ingest`` stores ``metadata["start_time_source"]``: :data:`RECORDING_SOURCE` when
the recording's own data carries a clock (phyphox ``meta/time.csv``, Sensor Logger, absolute
timestamps, a sidecar), else one of the :data:`FILE_TIME_SOURCES`, a file's time standing in:

* :data:`MTIME_SOURCE`: the file's (or, for a zip member with no usable time of its own,
  the archive's) modification time in the file system, UTC;
* :data:`ZIP_MEMBER_SOURCE`: a zip member's own modification time from the archive's
  Info-ZIP extended timestamp (extra field ``0x5455``, ``UT``) or NTFS times (``0x000a``),
  both exact UTC times;
* :data:`ZIP_MEMBER_LOCAL_SOURCE`: a zip member's MS-DOS date and time, which every zip
  entry has: the local time of the machine that made the archive, with no time zone,
  *taken as UTC* (so off by that machine's UTC offset, a few hours, not the days or
  weeks between recording and zipping that the archive's own modification time can be).

A recording handed over as bytes with neither a clock nor a file time gets
:data:`INGEST_TIME_SOURCE`, the time it was processed. None of these is a clock in the
recording: all four count as "no clock of its own".
"""

from __future__ import annotations

import struct
import zipfile
from collections.abc import Iterable
from datetime import UTC, datetime

#: the recording's own clock
RECORDING_SOURCE = "recording"
#: a file's (or a zip archive's) modification time in the file system
MTIME_SOURCE = "file modification time"
#: a zip member's exact UTC modification time (extended-timestamp or NTFS extra field)
ZIP_MEMBER_SOURCE = "zip member modification time"
#: a zip member's MS-DOS time: local time of the archiving machine, no time zone, taken as UTC
ZIP_MEMBER_LOCAL_SOURCE = "zip member modification time (no time zone)"
#: when the recording was processed: its bytes came with no clock and no file time
#: (a :class:`pedsense.crowd.pipeline.RecordingTask` built by hand with ``data`` and no
#: ``mtime``)
INGEST_TIME_SOURCE = "ingest time"
#: sources that stand in for a clock in the recording: a file's time, or the ingest time
FILE_TIME_SOURCES = (MTIME_SOURCE, ZIP_MEMBER_SOURCE, ZIP_MEMBER_LOCAL_SOURCE,
                     INGEST_TIME_SOURCE)

_UT = 0x5455  # Info-ZIP extended timestamp
_NTFS = 0x000A
_FILETIME_EPOCH = 116_444_736_000_000_000  # 1970-01-01 in 100 ns since 1601-01-01
#: what a zip tool writes for "no time" (zipfile's and many reproducible builds' default)
_DOS_NO_TIME = (1980, 1, 1, 0, 0, 0)


def _extra_fields(extra: bytes) -> Iterable[tuple[int, bytes]]:
    """(header id, data) of each field of a zip extra block; stops at a truncated field."""
    i = 0
    while i + 4 <= len(extra):
        hid, size = struct.unpack_from("<HH", extra, i)
        i += 4
        if i + size > len(extra):
            return
        yield hid, extra[i : i + size]
        i += size


def zip_extra_utc_mtime(extra: bytes) -> float | None:
    """The UTC modification time (Unix seconds) a zip extra block records, or ``None``.

    Reads the Info-ZIP extended timestamp (``0x5455``: a flags byte, bit 0 = modification
    time present, then that time as a little-endian unsigned 32-bit Unix time; the central
    directory's copy holds only the modification time whatever the flags say) and, failing
    that, the NTFS field (``0x000a``: 4 reserved bytes, then attributes; tag ``0x0001`` holds
    the modification, access and creation FILETIMEs, 100 ns since 1601-01-01 UTC).
    Truncated or malformed fields, and a time of 0, are ignored.
    """
    ntfs: float | None = None
    for hid, data in _extra_fields(extra):
        if hid == _UT:
            if len(data) >= 5 and data[0] & 1:
                (t,) = struct.unpack_from("<I", data, 1)
                if t > 0:
                    return float(t)
        elif hid == _NTFS and ntfs is None:
            j = 4
            while j + 4 <= len(data):
                tag, size = struct.unpack_from("<HH", data, j)
                j += 4
                if tag == 0x0001 and size >= 8 and j + 8 <= len(data):
                    (ft,) = struct.unpack_from("<Q", data, j)
                    if ft > _FILETIME_EPOCH:
                        ntfs = (ft - _FILETIME_EPOCH) / 1e7
                    break
                j += size
    return ntfs


def zip_member_time(info: zipfile.ZipInfo) -> tuple[float, str] | None:
    """A zip member's own modification time (Unix seconds) and its start-time source label.

    The extended-timestamp or NTFS extra field gives an exact UTC time
    (:data:`ZIP_MEMBER_SOURCE`); otherwise the MS-DOS ``date_time``, local time of the
    archiving machine, is taken as UTC (:data:`ZIP_MEMBER_LOCAL_SOURCE`). ``None`` when the
    member has neither (a DOS time of 1980-01-01 00:00:00, the "no time" value, or an
    impossible date).
    """
    t = zip_extra_utc_mtime(info.extra)
    if t is not None:
        return t, ZIP_MEMBER_SOURCE
    if tuple(info.date_time) == _DOS_NO_TIME:
        return None
    try:
        return datetime(*info.date_time, tzinfo=UTC).timestamp(), ZIP_MEMBER_LOCAL_SOURCE
    except (TypeError, ValueError):
        return None


def earliest_member_time(zf: zipfile.ZipFile) -> tuple[float, str] | None:
    """The earliest own time of an archive's files (an export's: it was written when the
    recording ended), exact UTC times preferred over DOS ones; hidden files and macOS
    ``__MACOSX`` forks are left out, as the readers leave them out. ``None`` if no file has one.
    """
    return earliest_time(i for i in zf.infolist() if not i.is_dir())


def earliest_time(infos: Iterable[zipfile.ZipInfo]) -> tuple[float, str] | None:
    """:func:`earliest_member_time` of some members of an archive (an export folder's files)."""
    from pedsense.recordings.bundle import is_junk

    exact: list[float] = []
    local: list[float] = []
    for info in infos:
        if is_junk(info.filename.replace("\\", "/")):
            continue
        got = zip_member_time(info)
        if got is not None:
            (exact if got[1] == ZIP_MEMBER_SOURCE else local).append(got[0])
    if exact:
        return min(exact), ZIP_MEMBER_SOURCE
    if local:
        return min(local), ZIP_MEMBER_LOCAL_SOURCE
    return None
