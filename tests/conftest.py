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


@pytest.fixture(scope="session")
def recordings_dir() -> Path:
    """The real phone recordings shipped beside the project (CC BY 4.0, see their README)."""
    if not RECORDINGS.is_dir():
        pytest.fail(f"real recordings not found at {RECORDINGS}")
    return RECORDINGS
