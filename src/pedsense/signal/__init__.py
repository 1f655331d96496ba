"""pedsense.signal: spectra, peaks, sub-bin interpolation, pacing, camel humps -> :func:`identify`.

Pure numpy/scipy; no file I/O.
"""

from pedsense.signal.identify import identify
from pedsense.signal.pacing import estimate_pacing_hz
from pedsense.signal.spectrum import spectrum
from pedsense.signal.types import BridgeMode, Identification, Peak, Spectrum

__all__ = [
    "BridgeMode",
    "Identification",
    "Peak",
    "Spectrum",
    "estimate_pacing_hz",
    "identify",
    "spectrum",
]
