"""Physical models: footbridge FE beam, biodynamic pedestrians, excitation. Pure numpy, no I/O.

* :class:`Footbridge`: the simply supported FE beam (its defaults are the paper's §3.1 bridge,
  :data:`PAPER_BRIDGE`); ``frequencies_hz``, ``modes``, Rayleigh damping, stiffness loss.
* :func:`standing_sdof`, :func:`walking_sdof` (:class:`BiodynamicSDOF`), :data:`GAITS`,
  :func:`walking_force`, :func:`jumping_force`: the paper's pedestrians (Eqs. 1-4, Table 2).
* :func:`coupled_modes`, :func:`crossing_frequencies_hz`: the bridge's frequencies with
  pedestrians on it (what a phone on a person feels).
* :func:`ambient_forces`, :func:`add_measurement_noise`: excitation and noise (Eq. 10).

SI units; names carry them (``length_m``, ``damping_Nspm`` = N s/m, ``stiffness_Npm`` = N/m).
"""

from pedsense.model.bridge import PAPER_BRIDGE, Footbridge, ModalBasis, hermite_shape
from pedsense.model.coupled_modes import CoupledModes, coupled_modes, crossing_frequencies_hz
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
    "PAPER_BRIDGE",
    "BiodynamicSDOF",
    "CoupledModes",
    "Footbridge",
    "Gait",
    "ModalBasis",
    "add_measurement_noise",
    "ambient_forces",
    "coupled_modes",
    "crossing_frequencies_hz",
    "hermite_shape",
    "jumping_force",
    "standing_sdof",
    "walking_force",
    "walking_sdof",
]
