"""Physical models: footbridge FE beam, biodynamic pedestrians, excitation. Pure numpy, no I/O."""

from pedsense.model.bridge import Footbridge, ModalBasis, hermite_shape
from pedsense.model.excitation import add_measurement_noise, ambient_forces
from pedsense.model.pedestrians import (
    GAITS,
    BiodynamicSDOF,
    Gait,
    jumping_force,
    standing_sdof,
    walking_force,
    walking_sdof,
)

__all__ = [
    "GAITS",
    "BiodynamicSDOF",
    "Footbridge",
    "Gait",
    "ModalBasis",
    "add_measurement_noise",
    "ambient_forces",
    "hermite_shape",
    "jumping_force",
    "standing_sdof",
    "walking_force",
    "walking_sdof",
]
