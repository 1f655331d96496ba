"""pedsense.crowd: many crossings of one bridge -> consensus modes, tracking, change flags.

* :func:`consensus` votes the bridge modes of a set of recordings (GUIDE §6:
  vote, do not average) from their peaks (:class:`CrowdPeaks`, or a store
  ``PeaksFrame``).
* :mod:`pedsense.crowd.tracking` windows a bridge's recordings in time, fixes a
  baseline and flags modes that leave their baseline band.
* :mod:`pedsense.crowd.pipeline` is the per-recording work (read -> identify ->
  peaks) for local processes or a Dask cluster, and the ingest into the store.
* :func:`pedsense.crowd.validate.crowd_validation` is the public crowd metric.
"""

from pedsense.crowd.aggregate import (
    CROWD_IDENTIFY_OPTIONS,
    Consensus,
    CrowdMode,
    CrowdPeaks,
    consensus,
    consensus_from_identifications,
    crowd_identify_options,
    peak_records,
)
from pedsense.crowd.tracking import Flag, Tracking, time_windows, track

__all__ = [
    "CROWD_IDENTIFY_OPTIONS",
    "Consensus",
    "CrowdMode",
    "CrowdPeaks",
    "Flag",
    "Tracking",
    "consensus",
    "consensus_from_identifications",
    "crowd_identify_options",
    "peak_records",
    "time_windows",
    "track",
]
