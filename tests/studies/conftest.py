"""Fixtures for the reproduction tests."""

from __future__ import annotations

import pytest


@pytest.fixture(autouse=True, scope="session")
def _single_threaded_blas():
    """Many tiny fits: OpenBLAS thread pools only slow them down on a busy machine."""
    from pedsense.studies.common import limit_blas_threads

    limit_blas_threads(1)
    yield
