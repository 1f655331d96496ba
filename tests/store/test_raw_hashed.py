"""The raw store keeps a source hashed once (ingest's "stored already?" hash) under that hash
only when it is still the hash of the bytes stored; a changed file is hashed again.

The stored file's name must be the SHA-256 of its bytes whatever the source did meanwhile.
"""

from __future__ import annotations

import hashlib
import os
import pickle
from pathlib import Path

import pytest

import pedsense.store.raw as raw
from pedsense.store.raw import HashedBytes, RawStore, hash_file


class _Spy:
    """Counts the raw module's SHA-256 hashers and the files it opens."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.hashes = 0
        self.opened: list[str] = []
        spy = self

        class _Hashlib:
            @staticmethod
            def sha256(*args: bytes) -> hashlib._Hash:
                spy.hashes += 1
                return hashlib.sha256(*args)

        def _open(path, *args, **kw):  # noqa: ANN001, ANN202
            spy.opened.append(os.fspath(path))
            return open(path, *args, **kw)  # noqa: SIM115 - the caller closes it

        monkeypatch.setattr(raw, "hashlib", _Hashlib)
        monkeypatch.setattr(raw, "open", _open, raising=False)


@pytest.fixture
def settled(monkeypatch):
    """Files written just now count as settled (no racy margin): only for files that nothing
    writes to unless the test does so itself, making sure their change time moves."""
    monkeypatch.setattr(raw, "_RACY_NS", 0)
    monkeypatch.setattr(raw, "_RACY_WHOLE_SECONDS_NS", 0)


def _stored_ok(store: RawStore, blob) -> bytes:  # noqa: ANN001
    data = store.path(blob.sha256).read_bytes()
    assert hashlib.sha256(data).hexdigest() == blob.sha256
    assert blob.size_bytes == len(data)
    return data


def _rewrite_in_place(p: Path, data: bytes) -> None:
    """Overwrite ``p`` with ``data`` (same size) and put its modification time back, until
    its change time has moved (a change within one tick of the clock may leave it)."""
    st = p.stat()
    while True:
        with open(p, "r+b") as f:
            f.write(data)
        os.utime(p, ns=(st.st_atime_ns, st.st_mtime_ns))
        now = p.stat()
        if now.st_ctime_ns != st.st_ctime_ns:
            assert (now.st_size, now.st_mtime_ns, now.st_ino) == (st.st_size, st.st_mtime_ns,
                                                                 st.st_ino)
            return


def test_an_unchanged_file_is_hashed_once(tmp_path, monkeypatch, settled):
    p = tmp_path / "rec.csv"
    p.write_bytes(b"time,az\n" + b"0.01,9.81\n" * 5000)
    store = RawStore(tmp_path / "raw", durable=False)
    spy = _Spy(monkeypatch)
    hashed = hash_file(p)
    assert hashed.fingerprint is not None and os.fspath(hashed) == str(p)
    blob = store.put(hashed)
    assert blob.sha256 == hashlib.sha256(p.read_bytes()).hexdigest()
    assert _stored_ok(store, blob) == p.read_bytes()
    assert spy.hashes == 1  # hash_file's; put copied without hashing again
    assert spy.opened == [str(p), str(p)]  # read to hash it, read to copy it
    # the same content again: found stored, not copied
    assert store.put(hash_file(p)) == blob
    assert spy.opened.count(str(p)) == 4 and spy.hashes == 2


def test_a_file_changed_in_place_since_it_was_hashed_is_hashed_again(tmp_path, monkeypatch,
                                                                      settled):
    p = tmp_path / "rec.csv"
    old = b"time,az\n" + b"0.01,9.81\n" * 500
    new = old.replace(b"9.81", b"9.82")
    p.write_bytes(old)
    hashed = hash_file(p)
    assert hashed.sha256 == hashlib.sha256(old).hexdigest()
    _rewrite_in_place(p, new)  # same size, same modification time, same inode
    store = RawStore(tmp_path / "raw", durable=False)
    spy = _Spy(monkeypatch)
    blob = store.put(hashed)
    assert blob.sha256 == hashlib.sha256(new).hexdigest() != hashed.sha256
    assert _stored_ok(store, blob) == new
    assert spy.hashes == 1  # the copy was hashed
    assert raw.sha256_of(hashed) == blob.sha256  # and so is what sha256_of says


def test_a_file_replaced_since_it_was_hashed_is_hashed_again(tmp_path, settled):
    p = tmp_path / "rec.csv"
    old = b"a,b\n1,2\n" * 300
    new = old.replace(b"1,2", b"3,4")
    p.write_bytes(old)
    hashed = hash_file(p)
    st = p.stat()
    (tmp_path / "other").write_bytes(new)
    os.utime(tmp_path / "other", ns=(st.st_atime_ns, st.st_mtime_ns))
    os.replace(tmp_path / "other", p)  # same size and times, another file
    blob = RawStore(tmp_path / "raw", durable=False).put(hashed)
    assert blob.sha256 == hashlib.sha256(new).hexdigest()


def test_a_file_changed_while_it_is_copied_is_named_by_the_copy(tmp_path, monkeypatch,
                                                                 settled):
    p = tmp_path / "rec.csv"
    old = b"a,b\n1,2\n" * 300
    p.write_bytes(old)
    hashed = hash_file(p)

    def open_and_change_after_reading(path, *args, **kw):  # noqa: ANN001, ANN202
        f = open(path, *args, **kw)  # noqa: SIM115 - put closes it
        if os.fspath(path) != str(p):
            return f  # the temporary copy, hashed again
        real_read = f.read

        class _F:
            def __getattr__(self, name):  # noqa: ANN001, ANN204
                return getattr(f, name)

            def read(self, n=-1):  # noqa: ANN001, ANN202
                chunk = real_read(n)
                if chunk:  # the copy has its bytes; now someone rewrites the file
                    _rewrite_in_place(p, old.replace(b"1,2", b"5,6"))
                return chunk

        return _F()

    monkeypatch.setattr(raw, "open", open_and_change_after_reading, raising=False)
    store = RawStore(tmp_path / "raw", durable=False)
    blob = store.put(hashed)
    # the copy holds the bytes read before the change, and is named by their hash
    assert _stored_ok(store, blob) == old


def test_a_file_changed_just_before_it_was_hashed_is_not_trusted(tmp_path):
    """Within the racy margin a later change might leave the change time as it was."""
    p = tmp_path / "rec.csv"
    p.write_bytes(b"a,b\n1,2\n")
    hashed = hash_file(p)  # written a moment ago
    assert hashed.fingerprint is None
    assert not hashed.unchanged(p.stat())
    blob = RawStore(tmp_path / "raw", durable=False).put(hashed)
    assert blob.sha256 == hashlib.sha256(b"a,b\n1,2\n").hexdigest()


def test_hashed_bytes_are_stored_under_their_hash_without_hashing_again(tmp_path, monkeypatch):
    data = b"member bytes " * 1000
    spy = _Spy(monkeypatch)
    hb = HashedBytes(data)
    assert hb == data and hb.sha256 == hashlib.sha256(data).hexdigest() and spy.hashes == 1
    store = RawStore(tmp_path / "raw", durable=False)
    blob = store.put(hb)
    assert blob.sha256 == hb.sha256 and _stored_ok(store, blob) == data
    assert spy.hashes == 1
    # to a worker process they travel as plain bytes (not hashed again on arrival)
    back = pickle.loads(pickle.dumps(hb))
    assert type(back) is bytes and back == data and spy.hashes == 1
