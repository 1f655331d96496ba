"""pedsense: pedestrian-sensed indirect footbridge frequency identification.

Layers (data flows one way, lower layers never import higher ones)::

    model -> simulate -> recordings -> signal -> crowd -> store -> studies / cli
"""

from pedsense.errors import InputError, PedsenseError, RecordingError

__version__ = "0.1.0"

__all__ = ["InputError", "PedsenseError", "RecordingError", "__version__"]
