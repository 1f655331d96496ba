"""Content-addressed folder of raw recording files.

A file whose SHA-256 is ``abcdef...`` lives, byte for byte unchanged and
read-only, at ``<root>/ab/cdef...`` (two hex digits of fan-out, then the other
62). Writes go to ``<root>/tmp/`` first and are moved into place with an atomic
rename, so a reader never sees a partial file. With ``durable=True`` the file
and its folder are fsync'ed before the rename is trusted.

The store writes the raw file *before* the database transaction that points at
it, so no database row ever names a missing file. If that transaction fails,
the file stays as an orphan: harmless (same content, same name, reused by the
next ingest of that file) and removable with :meth:`RawStore.orphans` /
:meth:`pedsense.store.Store.gc_raw`. A failed transaction does not delete it,
because another process may have referenced the same content meanwhile.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import re
import stat
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from pedsense.store.errors import StoreError
from pedsense.store.types import RawSource

_CHUNK = 1 << 20
_HEX64 = re.compile(r"^[0-9a-f]{64}$")


@dataclass(frozen=True)
class RawBlob:
    """A raw file in the folder: its hash, relative path and size in bytes."""

    sha256: str
    relpath: str
    size_bytes: int


def sha256_of(data: RawSource) -> str:
    """Hex SHA-256 of bytes or of a file's content."""
    h = hashlib.sha256()
    if isinstance(data, bytes | bytearray | memoryview):
        h.update(data)
    else:
        with open(data, "rb") as f:
            for chunk in iter(lambda: f.read(_CHUNK), b""):
                h.update(chunk)
    return h.hexdigest()


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class RawStore:
    """The content-addressed folder.

    Parameters
    ----------
    root
        The folder (created on first write).
    durable
        fsync each new file and its folder before reporting it stored.
    """

    def __init__(self, root: str | os.PathLike[str], *, durable: bool = True) -> None:
        self.root = Path(root).expanduser().resolve()
        self.durable = durable
        self._root_s = str(self.root)
        self._dirs: set[str] = set()
        self._counter = 0

    @staticmethod
    def relpath(sha256: str) -> str:
        """Path of a blob relative to the root, e.g. ``ab/cdef...``."""
        if not _HEX64.match(sha256):
            raise StoreError(f"not a lowercase hex SHA-256: {sha256!r}")
        return f"{sha256[:2]}/{sha256[2:]}"

    def path(self, sha256: str) -> Path:
        """Absolute path of a blob (whether or not it exists)."""
        return self.root / self.relpath(sha256)

    def exists(self, sha256: str) -> bool:
        """Whether the blob is in the folder."""
        return self.path(sha256).is_file()

    def _ensure_dir(self, path: str) -> None:
        if path not in self._dirs:
            os.makedirs(path, exist_ok=True)
            self._dirs.add(path)

    def _temp(self, tmp_dir: str) -> tuple[int, str]:
        """Open a new exclusive temporary file in ``tmp_dir`` (0444 once renamed)."""
        self._counter += 1
        name = f"incoming-{os.getpid()}-{id(self):x}-{self._counter}-{os.urandom(4).hex()}"
        path = os.path.join(tmp_dir, name)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        return fd, path

    def _target(self, sha: str) -> str:
        # plain strings: pathlib costs several microseconds per join
        return f"{self._root_s}/{sha[:2]}/{sha[2:]}"

    def _reuse(self, sha: str, size: int) -> RawBlob | None:
        """The blob if that content is already stored (its mtime refreshed), else None."""
        target = self._target(sha)
        try:
            st = os.stat(target)
        except FileNotFoundError:
            return None
        if st.st_size != size:
            return None
        # Refresh the mtime so a concurrent gc (which spares young files) cannot
        # remove it before the caller's database commit.
        with contextlib.suppress(OSError):
            os.utime(target)
        return RawBlob(sha, self.relpath(sha), size)

    def put(self, data: RawSource) -> RawBlob:
        """Store bytes or a copy of a file; return its blob (existing content is reused).

        A file is hashed while it is copied, so the stored bytes are exactly the
        hashed ones even if the source changes meanwhile.

        Raises
        ------
        StoreError
            If the source file cannot be read or the folder cannot be written.
        """
        tmp_dir = f"{self._root_s}/tmp"
        try:
            self._ensure_dir(tmp_dir)
        except OSError as exc:
            raise StoreError(f"cannot create raw folder {tmp_dir}: {exc.strerror or exc}") from None
        buf: bytes | None = None
        if isinstance(data, bytes | bytearray | memoryview):
            buf = bytes(data)
            sha = hashlib.sha256(buf).hexdigest()
            found = self._reuse(sha, len(buf))
            if found is not None:
                return found
        else:
            src = Path(data)
            try:
                f = open(src, "rb")
            except OSError as exc:
                raise StoreError(f"cannot read raw file {src}: {exc.strerror or exc}") from None
        tmp: str | None = None
        try:
            fd, tmp = self._temp(tmp_dir)
            with os.fdopen(fd, "wb") as out:
                if buf is not None:
                    out.write(buf)
                    size = len(buf)
                else:
                    h = hashlib.sha256()
                    size = 0
                    with f:
                        for chunk in iter(lambda: f.read(_CHUNK), b""):
                            h.update(chunk)
                            out.write(chunk)
                            size += len(chunk)
                    sha = h.hexdigest()
                os.fchmod(out.fileno(), stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH)
                if self.durable:
                    out.flush()
                    os.fsync(out.fileno())
            if buf is None:
                found = self._reuse(sha, size)
                if found is not None:
                    return found
            target = self._target(sha)
            parent = os.path.dirname(target)
            self._ensure_dir(parent)
            os.replace(tmp, target)
            tmp = None
            if self.durable:
                _fsync_dir(Path(parent))
            return RawBlob(sha, self.relpath(sha), size)
        except OSError as exc:
            raise StoreError(
                f"cannot write raw file under {self.root}: {exc.strerror or exc}"
            ) from None
        finally:
            if buf is None:
                f.close()
            if tmp is not None:
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(tmp)

    def iter_blobs(self) -> Iterator[tuple[str, Path]]:
        """Every blob in the folder as ``(sha256, path)``."""
        if not self.root.is_dir():
            return
        for sub in sorted(self.root.iterdir()):
            if len(sub.name) != 2 or not sub.is_dir():
                continue
            for f in sorted(sub.iterdir()):
                sha = sub.name + f.name
                if _HEX64.match(sha) and f.is_file():
                    yield sha, f

    def stale_temp_files(self, min_age_s: float) -> list[Path]:
        """Leftover temporary files (from crashed writes) older than ``min_age_s``."""
        tmp_dir = self.root / "tmp"
        if not tmp_dir.is_dir():
            return []
        now = time.time()
        return [p for p in tmp_dir.iterdir() if now - p.stat().st_mtime >= min_age_s]

    def orphans(self, referenced: set[str], min_age_s: float) -> list[Path]:
        """Blobs not in ``referenced`` whose mtime is at least ``min_age_s`` old."""
        now = time.time()
        out = []
        for sha, p in self.iter_blobs():
            if sha not in referenced:
                with contextlib.suppress(FileNotFoundError):
                    if now - p.stat().st_mtime >= min_age_s:
                        out.append(p)
        return out
