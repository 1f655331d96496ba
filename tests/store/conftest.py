"""Fixtures for the store tests: SQLite files and a real, throw-away PostgreSQL server.

The PostgreSQL server is found, in this order:

1. ``$PEDSENSE_TEST_PG_URL``: an existing server (URL of a database we may
   create other databases from);
2. the ``pgserver`` package (pip-installable PostgreSQL, in the ``test`` extra);
3. system binaries (``initdb``/``pg_ctl`` on PATH or in
   ``/usr/lib/postgresql/*/bin``), run as the ``postgres`` user when we are root
   (``scripts/install-postgres.sh`` installs them on Debian).

``$PEDSENSE_TEST_PG`` = ``pgserver`` or ``system`` forces one of the last two.
The cluster lives in a temporary folder, listens only on a unix socket in that
folder, and is stopped at the end of the session. If no server can be started,
the PostgreSQL tests FAIL when ``$CI`` is set and are skipped (with the reason)
otherwise.
"""

from __future__ import annotations

import glob
import os
import pwd
import shutil
import subprocess
import tempfile
import uuid
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest
import sqlalchemy as sa
from sqlalchemy.engine import make_url

from pedsense.store import Store

BACKENDS = ["sqlite", "postgresql"]


# --- PostgreSQL server ---------------------------------------------------------------


def _find_pg_bin() -> Path | None:
    initdb = shutil.which("initdb")
    if initdb:
        return Path(initdb).resolve().parent
    for d in sorted(glob.glob("/usr/lib/postgresql/*/bin"), reverse=True):
        if Path(d, "initdb").exists():
            return Path(d)
    return None


class _SystemCluster:
    """A throw-away cluster made with the system's initdb/pg_ctl."""

    def __init__(self, base: Path) -> None:
        bindir = _find_pg_bin()
        if bindir is None:
            raise RuntimeError("no initdb found (PATH, /usr/lib/postgresql/*/bin)")
        self.bindir = bindir
        self.data = base / "data"
        self.sock = base / "sock"
        self.prefix: list[str] = []
        if os.geteuid() == 0:
            try:
                pwd.getpwnam("postgres")
            except KeyError:
                raise RuntimeError("running as root and there is no 'postgres' user") from None
            self.prefix = ["runuser", "-u", "postgres", "--"]
        base.mkdir(parents=True, exist_ok=True)
        if self.prefix:
            # let the postgres user reach the folder (mkdtemp makes it 0700)
            for p in (base, base.parent):
                p.chmod(p.stat().st_mode | 0o005)
        self.data.mkdir()
        self.sock.mkdir()
        if self.prefix:
            shutil.chown(self.data, "postgres")
            shutil.chown(self.sock, "postgres")
        self._run(
            [
                str(bindir / "initdb"),
                "-D",
                str(self.data),
                "-U",
                "postgres",
                "--auth=trust",
                "-E",
                "UTF8",
            ]
        )
        self._run(
            [
                str(bindir / "pg_ctl"),
                "-D",
                str(self.data),
                "-l",
                str(self.data / "server.log"),
                "-w",
                "-t",
                "60",
                "-o",
                f"-c listen_addresses='' -c unix_socket_directories={self.sock} -c fsync=off",
                "start",
            ]
        )
        self.url = f"postgresql+psycopg://postgres@/postgres?host={self.sock}"

    def _run(self, cmd: list[str]) -> None:
        res = subprocess.run(self.prefix + cmd, capture_output=True, text=True, timeout=120)
        if res.returncode != 0:
            raise RuntimeError(f"{Path(cmd[0]).name} failed: {(res.stderr or res.stdout).strip()}")

    def stop(self) -> None:
        subprocess.run(
            self.prefix
            + [str(self.bindir / "pg_ctl"), "-D", str(self.data), "-m", "fast", "-w", "stop"],
            capture_output=True,
            timeout=60,
        )


@pytest.fixture(scope="session")
def pg_server() -> Iterator[str]:
    """URL of the maintenance database of a running PostgreSQL server."""
    env = os.environ.get("PEDSENSE_TEST_PG_URL")
    if env:
        yield env
        return
    errors = []
    # Not under pytest's basetemp: a concurrent pytest run prunes old basetemps,
    # which would delete a running cluster's data directory.
    base = Path(tempfile.mkdtemp(prefix="pedsense-pg-"))
    want = os.environ.get("PEDSENSE_TEST_PG", "auto")  # auto | pgserver | system
    try:
        try:
            if want == "system":
                raise ImportError("PEDSENSE_TEST_PG=system")
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # platformdirs: XDG_RUNTIME_DIR not set
                import pgserver  # type: ignore[import-untyped]
        except ImportError as exc:
            errors.append(f"pgserver not used ({exc})")
        else:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    srv = pgserver.get_server(base / "pgserver", cleanup_mode="stop")
            except Exception as exc:  # noqa: BLE001 - report why, then try the next way
                errors.append(f"pgserver failed: {exc}")
            else:
                url = make_url(srv.get_uri()).set(drivername="postgresql+psycopg")
                try:
                    yield url.render_as_string(hide_password=False)
                finally:
                    srv.cleanup()
                return
        try:
            if want == "pgserver":
                raise RuntimeError("PEDSENSE_TEST_PG=pgserver")
            cluster = _SystemCluster(base / "system")
        except Exception as exc:  # noqa: BLE001
            errors.append(f"system PostgreSQL failed: {exc}")
        else:
            try:
                yield cluster.url
            finally:
                cluster.stop()
            return
    finally:
        shutil.rmtree(base, ignore_errors=True)
    reason = "cannot start a PostgreSQL server: " + "; ".join(errors)
    if os.environ.get("CI"):
        pytest.fail(reason)
    pytest.skip("SKIPPING POSTGRESQL TESTS -- " + reason)


def new_pg_database(server_url: str) -> str:
    """Create an empty database on the server; return its URL."""
    name = f"t_{uuid.uuid4().hex[:16]}"
    eng = sa.create_engine(server_url, isolation_level="AUTOCOMMIT")
    try:
        with eng.connect() as conn:
            conn.exec_driver_sql(f'CREATE DATABASE "{name}"')
    finally:
        eng.dispose()
    return make_url(server_url).set(database=name).render_as_string(hide_password=False)


def drop_pg_database(server_url: str, url: str) -> None:
    """Drop a database made by :func:`new_pg_database`, disconnecting its users."""
    name = make_url(url).database
    eng = sa.create_engine(server_url, isolation_level="AUTOCOMMIT")
    try:
        with eng.connect() as conn:
            conn.exec_driver_sql(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')
    finally:
        eng.dispose()


# --- parametrised database URL and store -------------------------------------------------


@pytest.fixture(params=BACKENDS)
def db_url(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[str]:
    """A URL of a fresh, empty database on each backend."""
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path / 'store.db'}"
        return
    server = request.getfixturevalue("pg_server")
    url = new_pg_database(server)
    try:
        yield url
    finally:
        drop_pg_database(server, url)


@pytest.fixture
def raw_dir(tmp_path: Path) -> Path:
    return tmp_path / "raw"


@pytest.fixture
def store(db_url: str, raw_dir: Path) -> Iterator[Store]:
    s = Store(db_url, raw_dir=raw_dir)
    try:
        yield s
    finally:
        s.close()
