"""`ingest --scheduler` at an address where no usable Dask scheduler is: one line, exit 2,
nothing stored (the review: a web server there hung for ever, a junk reply gave a 78-line
traceback, a scheduler without workers hung)."""

from __future__ import annotations

import socket
import threading

import pytest

from pedsense.crowd import pipeline

from .conftest import write_variants


def _server(reply: bytes | None):
    """A TCP server on a free local port that accepts and then sends ``reply`` (or nothing,
    keeping the connection open); returns (address, stop)."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(4)
    stop = threading.Event()
    held = []

    def serve() -> None:
        sock.settimeout(0.2)
        while not stop.is_set():
            try:
                conn, _ = sock.accept()
            except OSError:
                continue
            held.append(conn)
            if reply is not None:
                try:
                    conn.sendall(reply)
                except OSError:
                    pass

    threading.Thread(target=serve, daemon=True).start()

    def close() -> None:
        stop.set()
        for c in held:
            c.close()
        sock.close()

    return f"tcp://127.0.0.1:{sock.getsockname()[1]}", close


def _ingest(tmp_path, run_cli, base_crowd, monkeypatch, address):
    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    db = f"sqlite:///{tmp_path / 'm.db'}"
    assert run_cli("bridge", "add", "B", "--span", "33", "--db", db).code == 0
    paths = write_variants(tmp_path / "recs", base_crowd, 2)
    r = run_cli("ingest", *paths, "--bridge", "B", "--db", db, "--scheduler", address, "--quiet")
    listed = run_cli("bridge", "list", "--db", db)
    return r, listed


@pytest.mark.parametrize("reply", [None, b"HTTP/1.0 200 OK\r\n\r\n" + b"\xff" * 64])
def test_something_that_is_no_scheduler_is_one_line(tmp_path, run_cli, base_crowd,
                                                      monkeypatch, reply):
    pytest.importorskip("distributed")
    monkeypatch.setattr(pipeline, "SCHEDULER_CONNECT_S", 3.0)
    address, close = _server(reply)
    try:
        r, listed = _ingest(tmp_path, run_cli, base_crowd, monkeypatch, address)
    finally:
        close()
    assert r.code == 2, r.err
    lines = r.err.strip().splitlines()
    assert len(lines) == 1 and f"cannot reach the Dask scheduler {address}" in lines[0], r.err
    assert "0 recording(s)" in listed.out


def test_a_scheduler_without_workers_is_one_line(tmp_path, run_cli, base_crowd, monkeypatch):
    distributed = pytest.importorskip("distributed")
    monkeypatch.setattr(pipeline, "SCHEDULER_WORKERS_S", 1.0)
    with distributed.LocalCluster(n_workers=0, dashboard_address=None) as cluster:
        r, listed = _ingest(tmp_path, run_cli, base_crowd, monkeypatch, cluster.scheduler_address)
    assert r.code == 2, r.err
    lines = r.err.strip().splitlines()
    assert len(lines) == 1 and "has no workers (waited 1 s)" in lines[0], r.err
    assert "0 recording(s)" in listed.out
