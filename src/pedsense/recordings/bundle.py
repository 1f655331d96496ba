"""Uniform access to a recording that is a file, a zip archive or an export folder."""

from __future__ import annotations

import zipfile
import zlib
from pathlib import Path, PurePosixPath

from pedsense.errors import RecordingError

#: Largest archive member read into memory (bytes); protects against zip bombs.
MAX_MEMBER_BYTES = 2_000_000_000


class Bundle:
    """The files of a zip archive or a folder, by relative POSIX path.

    A plain file is a bundle of one member (its own name).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.kind: str
        if self.path.is_dir():
            self.kind = "folder"
            self.names = sorted(
                p.relative_to(self.path).as_posix() for p in self.path.rglob("*") if p.is_file()
            )
        elif zipfile.is_zipfile(self.path):
            self.kind = "zip"
            try:
                with zipfile.ZipFile(self.path) as zf:
                    self.names = [i.filename for i in zf.infolist() if not i.is_dir()]
            except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
                raise RecordingError(f"{self.path}: damaged zip archive ({exc})") from exc
        else:
            self.kind = "file"
            self.names = [self.path.name]
        # Ignore macOS resource forks and hidden files.
        self.names = [
            n
            for n in self.names
            if not any(
                part.startswith(".") or part == "__MACOSX" for part in PurePosixPath(n).parts
            )
        ]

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
        """How a member is named in messages."""
        if self.kind == "zip":
            return f"{self.path}:{name}"
        if self.kind == "folder":
            return str(self.path / name)
        return str(self.path)

    def read(self, name: str, limit: int | None = None) -> bytes:
        """The bytes of one member (its first ``limit`` bytes when given)."""
        try:
            if self.kind == "zip":
                with zipfile.ZipFile(self.path) as zf:
                    info = zf.getinfo(name)
                    if info.file_size > MAX_MEMBER_BYTES:
                        raise RecordingError(
                            f"{self.label(name)}: member too large ({info.file_size} bytes)"
                        )
                    with zf.open(info) as fh:
                        return fh.read(-1 if limit is None else limit)
            with open(self.path / name if self.kind == "folder" else self.path, "rb") as fh:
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
