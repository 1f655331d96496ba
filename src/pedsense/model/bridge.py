"""Footbridge finite-element model: a simply supported Euler-Bernoulli beam (paper §2.2).

``N`` Hermitian (cubic) beam elements with consistent mass. Every node carries
a vertical translation and a rotation; the two supports keep only their
rotation. Global DOF ``2*i`` is the deflection of node ``i`` and ``2*i + 1`` its
rotation; the *free* DOFs are all of them except ``0`` and ``2*N``.

Sign convention inside the models: deflection and forces are positive
**downward** (gravity direction).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from numbers import Integral, Real

import numpy as np
import scipy.linalg

from pedsense.errors import InputError

#: Physical range of each beam parameter (generous: from a light rope bridge to a heavy
#: viaduct). Beyond it the FE matrices under- or overflow double precision.
PARAMETER_RANGES: dict[str, tuple[float, float, str]] = {
    "length_m": (0.1, 1e4, "m"),
    "flexural_rigidity_Nm2": (1.0, 1e15, "N m²"),
    "mass_per_length_kgm": (0.1, 1e7, "kg/m"),
}
#: Range of the closed-form first natural frequency of a structure worth simulating (Hz).
FIRST_FREQUENCY_RANGE_HZ = (0.01, 1000.0)
#: Most beam elements (the FE matrices are dense: 400 elements are 802 DOFs).
MAX_ELEMENTS = 400

#: The paper's footbridge (§3.1): span, EI, mass per length, elements, no damping (scenario
#: ``bridge`` table keys).
PAPER_BRIDGE: dict[str, float | int] = {
    "length_m": 33.0,
    "flexural_rigidity_Nm2": 1.389e9,
    "mass_per_length_kgm": 224.0,
    "elements": 10,
    "damping_ratio": 0.0,
}


def uniform_modal_mass_kg(mass_per_length_kgm: float, span_m: float) -> float:
    """m_b L / 2: the modal mass of every mode of a uniform simply supported span (sine
    modes normalised to 1 at their peak)."""
    return 0.5 * float(mass_per_length_kgm) * float(span_m)


@dataclass(frozen=True)
class ModalBasis:
    """Mass-normalised modes of the free-DOF system (``phi.T @ M @ phi = I``).

    ``phi_full`` has one row per *global* DOF (constrained rows are zero), one
    column per mode, ordered by increasing frequency.
    """

    omega_rad_s: np.ndarray
    phi_full: np.ndarray

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies (Hz), ascending: ``omega_rad_s / (2 pi)``."""
        return self.omega_rad_s / (2.0 * np.pi)

    def __repr__(self) -> str:
        f = self.frequencies_hz
        shown = ", ".join(f"{x:.4g}" for x in f[:4]) + (", ..." if f.size > 4 else "")
        return (f"ModalBasis({f.size} modes, {self.phi_full.shape[0]} DOFs, "
                f"frequencies_hz=[{shown}])")


def hermite_shape(xi: np.ndarray | float, le: float) -> tuple[np.ndarray, np.ndarray]:
    """Hermitian cubic shape functions and their x-derivatives at local ``xi`` in [0, 1].

    Returns ``(N, dN_dx)``, each of shape ``(..., 4)`` for the element DOFs
    (w_left, theta_left, w_right, theta_right).
    """
    xi = np.asarray(xi, dtype=float)
    n = np.stack(
        [
            1.0 - 3.0 * xi**2 + 2.0 * xi**3,
            le * (xi - 2.0 * xi**2 + xi**3),
            3.0 * xi**2 - 2.0 * xi**3,
            le * (-(xi**2) + xi**3),
        ],
        axis=-1,
    )
    dn = np.stack(
        [
            (-6.0 * xi + 6.0 * xi**2) / le,
            1.0 - 4.0 * xi + 3.0 * xi**2,
            (6.0 * xi - 6.0 * xi**2) / le,
            -2.0 * xi + 3.0 * xi**2,
        ],
        axis=-1,
    )
    return n, dn


def element_matrices(ei: float, mbar: float, le: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass matrices (4x4) of one Hermitian beam element."""
    k = (ei / le**3) * np.array(
        [
            [12.0, 6 * le, -12.0, 6 * le],
            [6 * le, 4 * le**2, -6 * le, 2 * le**2],
            [-12.0, -6 * le, 12.0, -6 * le],
            [6 * le, 2 * le**2, -6 * le, 4 * le**2],
        ]
    )
    m = (mbar * le / 420.0) * np.array(
        [
            [156.0, 22 * le, 54.0, -13 * le],
            [22 * le, 4 * le**2, 13 * le, -3 * le**2],
            [54.0, 13 * le, 156.0, -22 * le],
            [-13 * le, -3 * le**2, -22 * le, 4 * le**2],
        ]
    )
    return k, m


@dataclass(frozen=True)
class Footbridge:
    """Simply supported beam footbridge (defaults: the paper's §3.1 bridge, :data:`PAPER_BRIDGE`).

    Parameters
    ----------
    length_m, flexural_rigidity_Nm2, mass_per_length_kgm
        Span L (m), E_b I_b (N m^2) and mass per unit length (kg/m).
    elements
        Number of Hermitian elements N'.
    damping_ratio
        Rayleigh damping ratio xi given to modes 1 and 2 (Eq. 8); 0 means undamped.
    element_stiffness_factors
        Optional factor on EI per element (length ``elements``), e.g. 0.9 on the
        middle element for a 10 % stiffness loss; ``None`` means all 1.
    """

    length_m: float = 33.0
    flexural_rigidity_Nm2: float = 1.389e9
    mass_per_length_kgm: float = 224.0
    elements: int = 10
    damping_ratio: float = 0.0
    element_stiffness_factors: tuple[float, ...] | None = field(default=None)

    def __post_init__(self) -> None:
        for name in (*PARAMETER_RANGES, "damping_ratio"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, Real):
                raise InputError(f"bridge.{name} must be a number, got {v!r}")
        e = self.elements
        if isinstance(e, bool) or not isinstance(e, Integral):
            if isinstance(e, Real) and float(e).is_integer():
                object.__setattr__(self, "elements", int(e))  # 10.0 is 10 elements
            else:
                raise InputError(f"bridge.elements must be an integer from 2 to {MAX_ELEMENTS}, "
                                 f"got {e!r}")
        for name, (lo, hi, unit) in PARAMETER_RANGES.items():
            v = getattr(self, name)
            if not (lo <= v <= hi):  # also NaN
                raise InputError(f"bridge.{name} = {v:g} {unit} is outside the physical range "
                                 f"{lo:g} to {hi:g} {unit}")
        if int(self.elements) != self.elements or not (2 <= self.elements <= MAX_ELEMENTS):
            raise InputError(f"bridge.elements must be an integer from 2 to {MAX_ELEMENTS}, "
                             f"got {self.elements}")
        f1 = float(self.analytic_frequencies_hz(1)[0])
        lo, hi = FIRST_FREQUENCY_RANGE_HZ
        if not (lo <= f1 <= hi):
            raise InputError(f"bridge: {self.describe()} give a first natural frequency of "
                             f"{f1:.3g} Hz, outside the physical range {lo:g} to {hi:g} Hz")
        if not (0.0 <= self.damping_ratio < 1.0):
            raise InputError(f"bridge.damping_ratio must be in [0, 1), got {self.damping_ratio}")
        if self.element_stiffness_factors is not None:
            try:
                f = tuple(float(x) for x in self.element_stiffness_factors)
            except (TypeError, ValueError):
                raise InputError("bridge.element_stiffness_factors must be numbers, got "
                                 f"{self.element_stiffness_factors!r}") from None
            if len(f) != self.elements:
                raise InputError(
                    f"bridge.element_stiffness_factors has {len(f)} entries, expected {self.elements}"
                )
            if any(not (np.isfinite(x) and x > 0) for x in f):
                raise InputError("bridge.element_stiffness_factors must all be positive")
            object.__setattr__(self, "element_stiffness_factors", f)

    def describe(self) -> str:
        """The beam's parameters in one phrase, for messages."""
        return (f"L = {self.length_m:g} m, EI = {self.flexural_rigidity_Nm2:.4g} N m² and "
                f"m = {self.mass_per_length_kgm:g} kg/m")

    # ------------------------------------------------------------------ geometry
    @property
    def element_length_m(self) -> float:
        return self.length_m / self.elements

    @property
    def n_global_dofs(self) -> int:
        return 2 * (self.elements + 1)

    @cached_property
    def free_dofs(self) -> np.ndarray:
        """Global DOF indices kept (all but the two support translations)."""
        mask = np.ones(self.n_global_dofs, dtype=bool)
        mask[[0, 2 * self.elements]] = False
        return np.flatnonzero(mask)

    # ------------------------------------------------------------------ matrices
    @cached_property
    def _global_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.n_global_dofs
        k_g = np.zeros((n, n))
        m_g = np.zeros((n, n))
        le = self.element_length_m
        factors = self.element_stiffness_factors or (1.0,) * self.elements
        for e in range(self.elements):
            ke, me = element_matrices(
                self.flexural_rigidity_Nm2 * factors[e], self.mass_per_length_kgm, le
            )
            idx = slice(2 * e, 2 * e + 4)
            k_g[idx, idx] += ke
            m_g[idx, idx] += me
        return k_g, m_g

    @property
    def stiffness_matrix(self) -> np.ndarray:
        """K on the free DOFs."""
        k_g, _ = self._global_matrices
        f = self.free_dofs
        return k_g[np.ix_(f, f)]

    @property
    def mass_matrix(self) -> np.ndarray:
        """Consistent M on the free DOFs."""
        _, m_g = self._global_matrices
        f = self.free_dofs
        return m_g[np.ix_(f, f)]

    @cached_property
    def modes(self) -> ModalBasis:
        """All modes of the free-DOF model, mass-normalised."""
        try:
            w2, phi = scipy.linalg.eigh(self.stiffness_matrix, self.mass_matrix)
        except (np.linalg.LinAlgError, ValueError):
            w2 = phi = np.array([np.nan])
        if not (np.all(np.isfinite(w2)) and np.all(np.isfinite(phi)) and w2[0] > 0):
            raise InputError(f"bridge: the FE eigenproblem of {self.describe()} "
                             f"({self.elements} elements) has no finite, positive natural "
                             "frequencies; check the parameters and element_stiffness_factors")
        full = np.zeros((self.n_global_dofs, phi.shape[1]))
        full[self.free_dofs] = phi
        # fix the sign so each mode's largest translation is positive (reproducible output)
        for j in range(full.shape[1]):
            trans = full[0::2, j]
            if trans[np.argmax(np.abs(trans))] < 0:
                full[:, j] *= -1.0
        return ModalBasis(np.sqrt(w2), full)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """FE natural frequencies (Hz), ascending."""
        return self.modes.frequencies_hz

    def analytic_frequencies_hz(self, n_modes: int = 3) -> np.ndarray:
        """Closed form f_n = n^2 pi / (2 L^2) sqrt(EI / m) of the continuous uniform beam."""
        n = np.arange(1, n_modes + 1)
        return (
            n**2
            * np.pi
            / (2.0 * self.length_m**2)
            * np.sqrt(self.flexural_rigidity_Nm2 / self.mass_per_length_kgm)
        )

    # ------------------------------------------------------------------ damping
    @property
    def rayleigh_coefficients(self) -> tuple[float, float]:
        """(alpha0, beta0) of C = alpha0 M + beta0 K with xi on modes 1 and 2 (Eq. 8)."""
        w1, w2 = self.modes.omega_rad_s[:2]
        xi = self.damping_ratio
        return 2 * xi * w1 * w2 / (w1 + w2), 2 * xi / (w1 + w2)

    @property
    def damping_matrix(self) -> np.ndarray:
        a0, b0 = self.rayleigh_coefficients
        return a0 * self.mass_matrix + b0 * self.stiffness_matrix

    @property
    def modal_damping_ratios(self) -> np.ndarray:
        """xi_n = alpha0 / (2 w_n) + beta0 w_n / 2 for every mode."""
        a0, b0 = self.rayleigh_coefficients
        w = self.modes.omega_rad_s
        return a0 / (2 * w) + b0 * w / 2

    # ------------------------------------------------------------------ interpolation
    def locate(self, x_m: float) -> tuple[int, float]:
        """(element index, local coordinate xi in [0, 1]) of position ``x_m`` on the span."""
        if not (0.0 <= x_m <= self.length_m):
            raise InputError(f"position {x_m} m is off the span [0, {self.length_m}] m")
        le = self.element_length_m
        e = min(int(x_m // le), self.elements - 1)
        return e, (x_m - e * le) / le

    def location_vector(self, x_m: float) -> tuple[np.ndarray, np.ndarray]:
        """L_c(x) and its x-derivative on the *global* DOFs (Eq. 7, Hermitian interpolation)."""
        e, xi = self.locate(x_m)
        n, dn = hermite_shape(xi, self.element_length_m)
        lc = np.zeros(self.n_global_dofs)
        dlc = np.zeros(self.n_global_dofs)
        lc[2 * e : 2 * e + 4] = n
        dlc[2 * e : 2 * e + 4] = dn
        return lc, dlc

    def modal_shape(self, x_m: float) -> tuple[np.ndarray, np.ndarray]:
        """Every mode's deflection and slope at ``x_m`` (vectors over modes)."""
        lc, dlc = self.location_vector(x_m)
        phi = self.modes.phi_full
        return lc @ phi, dlc @ phi

    def with_stiffness_loss(self, element: int, fraction: float) -> Footbridge:
        """A copy with EI of ``element`` (0-based) reduced by ``fraction`` (0.1 = 10 % loss)."""
        if (isinstance(element, bool) or not isinstance(element, Integral)
                or not (0 <= element < self.elements)):
            raise InputError(f"element {element!r} does not exist (0..{self.elements - 1})")
        if not (0.0 <= fraction < 1.0):
            raise InputError(f"stiffness loss fraction must be in [0, 1), got {fraction}")
        f = list(self.element_stiffness_factors or (1.0,) * self.elements)
        f[element] *= 1.0 - fraction
        return replace(self, element_stiffness_factors=tuple(f))
