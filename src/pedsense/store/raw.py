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

A caller that hashed a source already (ingest does, to skip files stored before) hands
:meth:`RawStore.put` a :class:`HashedBytes` or a :class:`HashedFile` instead, so the bytes
are not hashed a second time; see those for when the earlier hash is trusted.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import re
import stat
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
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
    known = _known_sha256(data)
    if known is not None:
        return known
    h = hashlib.sha256()
    if isinstance(data, bytes | bytearray | memoryview):
        h.update(data)
    else:
        with open(data, "rb") as f:
            for chunk in iter(lambda: f.read(_CHUNK), b""):
                h.update(chunk)
    return h.hexdigest()


class HashedBytes(bytes):
    """Bytes that carry their SHA-256 (``.sha256``), computed once, from themselves.

    Bytes cannot change, so the hash is always theirs: :meth:`RawStore.put` uses it
    instead of hashing them again. Pickled (to a worker process) they travel as plain
    bytes, without being hashed again on arrival.
    """

    sha256: str

    def __new__(cls, data: bytes | bytearray | memoryview) -> HashedBytes:
        self = super().__new__(cls, data)
        self.sha256 = hashlib.sha256(self).hexdigest()
        return self

    def __reduce__(self) -> tuple[type[bytes], tuple[bytes]]:
        return bytes, (bytes(self),)


#: A file whose status last changed less than this before :func:`hash_file` began is hashed
#: again by :meth:`RawStore.put` (see :class:`HashedFile`): a change right after the hash
#: may leave the change time as it was when it falls in the same tick of the file system's
#: clock. 0.25 s covers a kernel clock tick (at most 10 ms) and file systems keeping
#: hundredths of seconds; a change time in whole seconds (FAT keeps two) takes 3 s.
_RACY_NS = 250_000_000
_RACY_WHOLE_SECONDS_NS = 3_000_000_000


def _fingerprint(st: os.stat_result) -> tuple[int, int, int, int, int]:
    """What any change of a file's bytes changes: its device and inode (a new file renamed
    over it), size, modification time and status-change time (``ctime``, which every write
    sets to the kernel's clock and no program can set back)."""
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)


@dataclass(frozen=True)
class HashedFile(os.PathLike[str]):
    """A file's path (``os.fspath`` gives it) with the SHA-256 of its bytes when
    :func:`hash_file` read them.

    The file may change before :meth:`RawStore.put` copies it, so the hash is not simply
    trusted. ``put`` uses it only if the file's :func:`os.fstat` (device, inode, size,
    modification and status-change times) is the same when the copy begins and ends as
    when it was hashed, and its status had last changed well before the hash began
    (``fingerprint`` is None otherwise). A change of the bytes changes the status-change
    time, so the bytes copied are the bytes hashed. Otherwise ``put`` hashes the bytes it
    copies, as for a plain path, and stores them under that hash: the stored file's name
    is the SHA-256 of its bytes either way. (What this does not see: writes through a
    shared memory map not yet synced, which POSIX lets update the times later, and a
    network file system whose server clock runs behind this machine's.)
    """

    path: str
    sha256: str
    size_bytes: int
    fingerprint: tuple[int, int, int, int, int] | None = field(default=None, repr=False)

    def __fspath__(self) -> str:
        return self.path

    def unchanged(self, st: os.stat_result) -> bool:
        """Whether ``st`` (the file's status now) shows the bytes that were hashed."""
        return self.fingerprint is not None and _fingerprint(st) == self.fingerprint


def hash_file(path: str | os.PathLike[str]) -> HashedFile:
    """The file's SHA-256 as a :class:`HashedFile`, for :meth:`RawStore.put` to reuse.

    Raises
    ------
    OSError
        The file cannot be read.
    """
    h = hashlib.sha256()
    size = 0
    with open(path, "rb") as f:
        before = os.fstat(f.fileno())
        start = time.time_ns()
        for chunk in iter(lambda: f.read(_CHUNK), b""):
            h.update(chunk)
            size += len(chunk)
        after = os.fstat(f.fileno())
    racy = _RACY_WHOLE_SECONDS_NS if before.st_ctime_ns % 1_000_000_000 == 0 else _RACY_NS
    trusted = (stat.S_ISREG(before.st_mode) and before.st_size == size
               and _fingerprint(before) == _fingerprint(after)
               and start - before.st_ctime_ns >= racy)
    return HashedFile(os.fspath(path), h.hexdigest(), size,
                      _fingerprint(before) if trusted else None)


def _known_sha256(data: RawSource) -> str | None:
    """The SHA-256 a :class:`HashedBytes` carries, or a :class:`HashedFile`'s if the file
    is unchanged since (:meth:`HashedFile.unchanged`); else None."""
    if isinstance(data, HashedBytes):
        return data.sha256
    if isinstance(data, HashedFile):
        try:
            st = os.stat(data.path)
        except OSError:
            return None
        return data.sha256 if data.unchanged(st) else None
    return None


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
        hashed ones even if the source changes meanwhile. :class:`HashedBytes`, and a
        :class:`HashedFile` whose file is unchanged since it was hashed, are not hashed
        again: their hash is that of the bytes stored (a file found changed while it is
        copied is hashed from the copy).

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
            if isinstance(data, HashedBytes):
                buf, sha = data, data.sha256
            else:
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
            # A file is read again here, so its earlier hash (HashedFile) names the copy only
            # if fstat shows the file as it was when hashed, both before and after the copy
            # (any change of its bytes moves its change time). Else the bytes copied are
            # hashed, and a file changed during the copy is hashed from the copy: the stored
            # file's name is always the SHA-256 of its bytes.
            known: str | None = None
            if buf is None and isinstance(data, HashedFile) and data.unchanged(
                    os.fstat(f.fileno())):
                known = data.sha256
                found = self._reuse(known, data.size_bytes)
                if found is not None:
                    return found
            fd, tmp = self._temp(tmp_dir)
            with os.fdopen(fd, "wb") as out:
                if buf is not None:
                    out.write(buf)
                    size = len(buf)
                else:
                    h = None if known is not None else hashlib.sha256()
                    size = 0
                    for chunk in iter(lambda: f.read(_CHUNK), b""):
                        if h is not None:
                            h.update(chunk)
                        out.write(chunk)
                        size += len(chunk)
                    if h is not None:
                        sha = h.hexdigest()
                    elif (isinstance(data, HashedFile) and size == data.size_bytes
                          and data.unchanged(os.fstat(f.fileno()))):
                        sha = data.sha256
                    else:  # changed while it was copied: the copy's own bytes name it
                        out.flush()
                        sha = sha256_of(tmp)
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
