"""Reading any supported recording file into a :class:`Recording`.

``read_recording`` is the one entry point the CLI and higher layers use.
(Format auto-detection for phone apps is added by the readers in this package.)
"""

from __future__ import annotations

import os
from pathlib import Path

from pedsense.errors import RecordingError
from pedsense.recordings.pedsense_csv import read_pedsense_csv
from pedsense.recordings.recording import Recording


def read_recording(
    path: str | os.PathLike, format: str = "auto", column: str | None = None
) -> Recording:
    """Read ``path`` (file, zip or export folder) and return its vertical acceleration.

    ``column`` selects one pedestrian column of a multi-column pedsense CSV.
    """
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"{path}: no such file or folder")
    recs = read_pedsense_csv(path)
    if column is None:
        if len(recs) > 1:
            names = ", ".join(r.metadata["column"] for r in recs)
            raise RecordingError(f"{path}: several pedestrian columns ({names}); choose one with --column")
        return recs[0]
    for r in recs:
        if r.metadata["column"] == column:
            return r
    raise RecordingError(f"{path}: no column {column!r}")
