"""Recordings: the :class:`Recording` type, phone-file readers, vertical extraction, timing.

Entry points: :func:`read_recording` (one record from any supported file, zip
or export folder), :func:`read_recordings` (all records, e.g. every pedestrian
column of a simulation CSV), :func:`detect_format`, :data:`FORMATS`, and
:func:`inspect_recording` (the report behind ``pedsense inspect``). Writers:
:func:`write_phyphox_csv` and :func:`phyphox_with_g_text` (a record as a phyphox
"Acceleration with g" export), :func:`export_simulation` (what ``pedsense simulate --out``
writes).
"""

from pedsense.recordings.inspect import inspect_recording
from pedsense.recordings.io import FORMATS, detect_format, read_recording, read_recordings
from pedsense.recordings.recording import ACTIVITIES, Recording
from pedsense.recordings.timing import regularise, require_bandwidth
from pedsense.recordings.writers import export_simulation, phyphox_with_g_text, write_phyphox_csv

__all__ = [
    "ACTIVITIES",
    "FORMATS",
    "Recording",
    "detect_format",
    "export_simulation",
    "inspect_recording",
    "phyphox_with_g_text",
    "read_recording",
    "read_recordings",
    "regularise",
    "require_bandwidth",
    "write_phyphox_csv",
]
