"""atomic_write_text: the one writer behind every text file pedsense writes."""

from __future__ import annotations

import os
import threading

import pytest

from pedsense.recordings import writers
from pedsense.recordings.writers import atomic_write_text


def test_writes_utf8_text_as_given_and_makes_the_folders(tmp_path):
    p = tmp_path / "a" / "b" / "out.txt"
    atomic_write_text(p, "m/s²\r\nline 2\n")
    assert p.read_bytes() == "m/s²\r\nline 2\n".encode()
    assert os.listdir(p.parent) == ["out.txt"]


def test_the_file_gets_the_umask_not_a_private_mode(tmp_path):
    old = os.umask(0o022)
    try:
        atomic_write_text(tmp_path / "out.txt", "x")
    finally:
        os.umask(old)
    assert (tmp_path / "out.txt").stat().st_mode & 0o777 == 0o644


@pytest.mark.parametrize("where", ["while writing", "at the rename"])
def test_a_failure_leaves_the_old_file_and_no_temporary_file(tmp_path, monkeypatch, where):
    p = tmp_path / "out.csv"
    p.write_text("old\n")
    text = "new\n" * 100_000
    if where == "while writing":
        text += "\udc80"  # a lone surrogate: UTF-8 cannot encode it
        err: type[BaseException] = UnicodeEncodeError
    else:
        def fail(src, dst):
            assert os.path.getsize(src) == 400_000  # the new text was all written
            raise OSError("disk went away")

        monkeypatch.setattr(writers.os, "replace", fail)
        err = OSError
    with pytest.raises(err, match="surrogates not allowed" if err is UnicodeEncodeError
                       else "disk went away"):
        atomic_write_text(p, text)
    assert p.read_text() == "old\n"
    assert os.listdir(tmp_path) == ["out.csv"]


def test_threads_writing_one_path_at_once_never_collide(tmp_path):
    p = tmp_path / "out.txt"
    errors: list[BaseException] = []

    def write(k: int) -> None:
        try:
            for _ in range(30):
                atomic_write_text(p, f"{k}\n" * 20_000)
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=write, args=(k,)) for k in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    lines = p.read_text().splitlines()
    assert len(lines) == 20_000 and len(set(lines)) == 1  # one writer's whole text
    assert os.listdir(tmp_path) == ["out.txt"]
