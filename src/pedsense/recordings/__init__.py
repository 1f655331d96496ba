"""Recordings: the :class:`Recording` type, phone-file readers, vertical extraction, timing.

Entry points: :func:`read_recording` (one record from any supported file, zip
or export folder), :func:`read_recordings` (all records, e.g. every pedestrian
column of a simulation CSV), :func:`detect_format`, :data:`FORMATS`, and
:func:`inspect_recording` (the report behind ``pedsense inspect``).
"""

from pedsense.recordings.inspect import inspect_recording
from pedsense.recordings.io import FORMATS, detect_format, read_recording, read_recordings
from pedsense.recordings.recording import ACTIVITIES, Recording
from pedsense.recordings.timing import regularise, require_bandwidth

__all__ = [
    "ACTIVITIES",
    "FORMATS",
    "Recording",
    "detect_format",
    "inspect_recording",
    "read_recording",
    "read_recordings",
    "regularise",
    "require_bandwidth",
]
