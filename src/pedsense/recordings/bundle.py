"""Uniform access to a recording that is a file, a zip archive or an export folder.

A zip is read as the folder it was made from: ``zip -r exp.zip exp/``, macOS Finder's
"Compress" and Windows' "Send to > Compressed folder" put every file under the folder's own
name (``exp/meta/time.csv``), so when all members sit under one top-level folder (a chain of
them: ``day/exp/``), the bundle's names are relative to it (:attr:`Bundle.root`). Junk
members are never part of a bundle: macOS ``__MACOSX/`` resource forks, ``._*`` AppleDouble
files, ``.DS_Store`` and any other hidden file or folder (:func:`is_junk`).
"""

from __future__ import annotations

import zipfile
import zlib
from collections.abc import Iterable
from pathlib import Path, PurePosixPath

from pedsense.errors import RecordingError

#: Largest archive member read into memory (bytes); protects against zip bombs.
MAX_MEMBER_BYTES = 2_000_000_000


def special_file_kind(path: str | Path) -> str | None:
    """What ``path`` is when it exists and is neither a regular file nor a folder (after
    symbolic links): ``"a named pipe (FIFO)"``, ``"a socket"``, ``"a character device"``, ``"a
    block device"``; ``None`` for a regular file, a folder or a path that does not exist.

    Reading such a path can block for ever (a FIFO with no writer) or never end (a device), so
    the readers refuse it before opening it."""
    import stat

    try:
        mode = Path(path).stat().st_mode
    except (OSError, ValueError):
        return None
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return None
    for test, kind in ((stat.S_ISFIFO, "a named pipe (FIFO)"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device")):
        if test(mode):
            return kind
    return "a special file"


def member_name(name: str) -> str | None:
    """A zip member's name without ``./`` and repeated separators (``\\`` counts as ``/``, as
    old Windows tools write it); ``None`` if absolute or with ``..``: such a member is unsafe."""
    unix = name.replace("\\", "/")
    parts = [p for p in unix.split("/") if p not in ("", ".")]
    if unix.startswith("/") or ".." in parts or not parts:
        return None
    return "/".join(parts)


def is_junk(name: str) -> bool:
    """A file no recording is in: under ``__MACOSX/`` (macOS resource forks), or a hidden file
    or under a hidden folder (``._*`` AppleDouble files, ``.DS_Store``)."""
    return any(p.startswith(".") or p == "__MACOSX" for p in PurePosixPath(name).parts)


def common_root(names: Iterable[str]) -> str:
    """The folder every name lies under, descending while there is one folder only
    (``"day/exp/"``; ``""`` when the names do not share one). A folder named ``meta`` is
    never the root: it is phyphox's, inside the export."""
    root = ""
    rest = list(names)
    while rest:
        heads = {n.split("/", 1)[0] for n in rest}
        if len(heads) != 1 or any("/" not in n for n in rest):
            break
        head = heads.pop()
        if head.lower() == "meta":
            break
        root += head + "/"
        rest = [n.split("/", 1)[1] for n in rest]
    return root


class Bundle:
    """The files of a zip archive or a folder, by relative POSIX path.

    A plain file is a bundle of one member (its own name). For a zip, ``names`` are the
    members' normalised names (:func:`member_name`) relative to :attr:`root`, the one
    top-level folder they all sit under (``""`` if none); members with an unsafe name (``..``,
    absolute) or one that repeats another's are left out (``unsafe`` counts them), and then
    no root is looked for.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.kind: str
        self.root = ""
        self.unsafe = 0
        self._raw: dict[str, str] = {}  # a zip member's full normalised name -> its name
        if self.path.is_dir():
            self.kind = "folder"
            names = sorted(
                p.relative_to(self.path).as_posix() for p in self.path.rglob("*") if p.is_file()
            )
        elif zipfile.is_zipfile(self.path):
            self.kind = "zip"
            try:
                with zipfile.ZipFile(self.path) as zf:
                    raw = [i.filename for i in zf.infolist() if not i.is_dir()]
            except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
                raise RecordingError(f"{self.path}: damaged zip archive ({exc})") from exc
            for r in raw:
                norm = member_name(r)
                if norm is not None and is_junk(norm):
                    continue
                if norm is None or norm in self._raw:
                    self.unsafe += 1
                else:
                    self._raw[norm] = r
            names = list(self._raw)
            if not self.unsafe:
                self.root = common_root(names)
            names = [n[len(self.root):] for n in names]
        else:
            self.kind = "file"
            names = [self.path.name]
        # Ignore macOS resource forks and hidden files.
        self.names = [n for n in names if not is_junk(n)]

    def sub(self, folder: str) -> Bundle:
        """The bundle of the files under ``folder`` (one of ``names``' folders, ``"a/b/"``)."""
        view = object.__new__(Bundle)
        view.path, view.kind, view.unsafe, view._raw = self.path, self.kind, self.unsafe, self._raw
        view.root = self.root + folder
        view.names = [n[len(folder):] for n in self.names if n.startswith(folder)]
        return view

    def find(self, *candidates: str) -> str | None:
        """First member whose path or base name equals one of ``candidates`` (case-insensitive)."""
        lowered = {n.lower(): n for n in self.names}
        bases: dict[str, str] = {}
        for n in sorted(self.names, key=lambda s: s.count("/")):
            bases.setdefault(PurePosixPath(n).name.lower(), n)
        for c in candidates:
            c = c.lower()
            if c in lowered:
                return lowered[c]
            if c in bases:
                return bases[c]
        return None

    def label(self, name: str) -> str:
        """How a member is named in messages (a zip member by its name in the archive)."""
        if self.kind == "zip":
            return f"{self.path}:{self.root}{name}"
        if self.kind == "folder":
            return str(self.path / self.root / name)
        return str(self.path)

    def read(self, name: str, limit: int | None = None) -> bytes:
        """The bytes of one member (its first ``limit`` bytes when given)."""
        try:
            if self.kind == "zip":
                with zipfile.ZipFile(self.path) as zf:
                    info = zf.getinfo(self._raw[self.root + name])
                    if info.file_size > MAX_MEMBER_BYTES:
                        raise RecordingError(
                            f"{self.label(name)}: member too large ({info.file_size} bytes)"
                        )
                    with zf.open(info) as fh:
                        return fh.read(-1 if limit is None else limit)
            target = self.path / self.root / name if self.kind == "folder" else self.path
            with open(target, "rb") as fh:
                return fh.read(-1 if limit is None else limit)
        except RecordingError:
            raise
        except (
            zipfile.BadZipFile,
            zlib.error,
            KeyError,
            OSError,
            ValueError,
            EOFError,
            RuntimeError,
            NotImplementedError,
        ) as exc:
            raise RecordingError(f"{self.label(name)}: cannot read ({exc})") from exc
