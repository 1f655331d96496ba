"""pedsense.crowd: many crossings of one bridge -> consensus modes, tracking, change flags.

* :func:`consensus` votes the bridge modes of a set of recordings (GUIDE §6:
  vote, do not average) from their peaks (:class:`CrowdPeaks`, or a store
  ``PeaksFrame``).
* :mod:`pedsense.crowd.tracking` windows a bridge's recordings in time, fixes a
  baseline and flags modes that leave their baseline band.
* :mod:`pedsense.crowd.pipeline` is the per-recording work (read -> identify ->
  peaks) for local processes or a Dask cluster, and the ingest into the store
  (:func:`ingest_paths`, what ``pedsense ingest`` does).
* :func:`bridge_status` (``pedsense bridge status``) reads a bridge's peaks from the store,
  votes their consensus and tracks them; :func:`save_tracking` keeps the windows' consensus.
* :func:`pedsense.crowd.validate.crowd_validation` is the public crowd metric.
"""

import importlib
from typing import Any

#: Where each name of the package lives: imported on first use (PEP 562), so that importing a
#: light submodule (``pedsense.crowd.start_times``, as ``pedsense --help`` does) does not load
#: identification and scipy.
_LAZY = {
    **{name: "pedsense.crowd.aggregate" for name in (
        "CROWD_IDENTIFY_OPTIONS", "Consensus", "CrowdMode", "CrowdPeaks", "consensus",
        "consensus_from_identifications", "crowd_identify_options", "PeakRecord", "peak_records")},
    **{name: "pedsense.crowd.tracking" for name in ("Flag", "Tracking", "time_windows", "track")},
    **{name: "pedsense.crowd.status" for name in ("BridgeStatus", "bridge_status", "save_tracking")},
    "ingest_paths": "pedsense.crowd.pipeline",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pedsense.crowd' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
