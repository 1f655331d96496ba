"""Shared fixtures.

``run_cli`` runs the pedsense CLI in-process and returns (exit_code, stdout, stderr).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[2] / "shared"
RECORDINGS = SHARED / "recordings"


@dataclass
class CliResult:
    code: int
    out: str
    err: str


@pytest.fixture
def run_cli(capsys):
    from pedsense.cli import run

    def _run(*args: str | os.PathLike) -> CliResult:
        capsys.readouterr()
        code = run([str(a) for a in args])
        captured = capsys.readouterr()
        return CliResult(code, captured.out, captured.err)

    return _run


@pytest.fixture
def db(tmp_path, run_cli, monkeypatch):
    """A fresh SQLite store (raw files under tmp_path) holding bridge "B" (33 m span)."""
    monkeypatch.setenv("PEDSENSE_RAW_DIR", str(tmp_path / "raw"))
    url = f"sqlite:///{tmp_path / 'mon.db'}"
    assert run_cli("bridge", "add", "B", "--span", "33", "--db", url).code == 0
    return url


@pytest.fixture(scope="session")
def recordings_dir() -> Path:
    """The real phone recordings shipped beside the project (CC BY 4.0, see their README)."""
    if not RECORDINGS.is_dir():
        pytest.fail(f"real recordings not found at {RECORDINGS}")
    return RECORDINGS
