"""pedsense.studies: the paper's scenarios, Table 3, every figure's study, parametric sweeps.

Modules
-------
``paper``       the paper's parameters, published numbers and statements (quoted, not computed)
``scenarios``   builders of the §3 scenarios and their §4 variants
``methods``     the paper's FFT-bin method and pedsense's estimator, side by side
``table3``      Table 3 over one seed and over many
``standing``, ``jumping``, ``walking``, ``parametric``   the figure studies (Figs. 4-19)
``registry``    every study by name; ``report`` runs them all and writes the report
``sweep``       grids / random draws over scenario parameters, in parallel
``gait_baseline``   a real walking recording added to a simulated crossing (``simulate --gait-baseline``)
``common``      shared by the studies: the result type, spectral measures, data writers
``plotting``    matplotlib helpers of the studies (Agg backend)

Heavy imports (matplotlib, pandas) happen inside the functions that need them.
The main entry points are available lazily from this package.
"""

from __future__ import annotations

from typing import Any

_LAZY = {
    "run_study": "pedsense.studies.registry",
    "study_names": "pedsense.studies.registry",
    "reproduce_all": "pedsense.studies.report",
    "run_table3": "pedsense.studies.table3",
    "load_sweep": "pedsense.studies.sweep",
    "run_sweep": "pedsense.studies.sweep",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'pedsense.studies' has no attribute {name!r}")
