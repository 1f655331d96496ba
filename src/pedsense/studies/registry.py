"""Every reproducible study by name (``table3``, ``fig4`` ... ``fig19``)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from pedsense.errors import InputError
from pedsense.studies import jumping, parametric, standing, table3, walking
from pedsense.studies.common import StudyResult

StudyFn = Callable[..., StudyResult]

STUDIES: dict[str, StudyFn] = {
    "table3": table3.table3_study,
    "fig4": standing.fig4,
    "fig5": standing.fig5,
    "fig7": jumping.fig7,
    "fig8": jumping.fig8,
    "fig9": jumping.fig9,
    "fig11": walking.fig11,
    "fig12": walking.fig12,
    "fig13": walking.fig13,
    "fig14": parametric.fig14,
    "fig15": parametric.fig15,
    "fig16": parametric.fig16,
    "fig17": parametric.fig17,
    "fig18": parametric.fig18,
    "fig19": parametric.fig19,
}

#: rough relative cost of each study (progress-bar units = simulations + figures)
WORK_UNITS: dict[str, int] = {
    "table3": 3 + 3 * 20, "fig4": 1, "fig5": 9, "fig7": 1, "fig8": 1, "fig9": 4, "fig11": 1,
    "fig12": 1, "fig13": 1, "fig14": 16, "fig15": 4, "fig16": 9, "fig17": 15, "fig18": 4,
    "fig19": 12,
}


def study_names() -> list[str]:
    return list(STUDIES)


def run_study(name: str, out: str | Path, seed: int = 0, progress: Any = None,
              **kwargs: Any) -> StudyResult:
    """Run one study, writing its files into ``out``."""
    if name not in STUDIES:
        raise InputError(f"unknown study {name!r}; choose from {', '.join(STUDIES)} or all")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return STUDIES[name](out, seed=seed, progress=progress, **kwargs)
