"""Scenario: what to simulate, validated on load (TOML or dict).

The TOML layout is a contract other tools rely on::

    [bridge]      length_m, flexural_rigidity_Nm2, mass_per_length_kgm, elements, damping_ratio
    [ambient]     force_std_N, seed
    [noise]       level (Eq. 10, 0.05 = 5 %), seed            (optional)
    [simulation]  duration_s, sample_rate_hz, solver, time_step_s, ...
    [[pedestrians]] activity = standing | jumping | walking, mass_kg, ...

Unknown keys, impossible values and values of the wrong type are errors that name the key.
Types are strict: ``length_m = "33"`` or ``length_m = true`` is refused, not read as 33 m or
1 m; a whole number is fine where a real one is expected (``length_m = 33``), not the reverse.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    Strict,
    ValidationError,
    field_validator,
    model_validator,
)

from pedsense.errors import InputError
from pedsense.model.bridge import MAX_ELEMENTS, Footbridge
from pedsense.model.limits import PEDESTRIAN_MASS_RANGE_KG, SPEED_RANGE_MPS
from pedsense.model.pedestrians import (
    GAITS,
    JUMP_CYCLE_S,
    JUMPING_RANGE_HZ,
    PACING_RANGE_HZ,
    WALKING_HARMONICS,
    walking_coefficients,
)

# the output rate's range (Hz) is the phone rates pedsense's CSV reader accepts, so that every
# record ``simulate`` writes can be read back
from pedsense.recordings.plausibility import MAX_SAMPLE_RATE_HZ, MIN_SAMPLE_RATE_HZ

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]

#: Most step samples (integration steps x pedestrians) a scenario may ask for. The solver
#: keeps every pedestrian's position, velocity and force at every step (about 230 bytes
#: per step sample in all): at the limit 10 000 s of one pedestrian at the default 0.5 ms
#: step, about 5 GB of memory.
MAX_STEP_SAMPLES = 20_000_000
DEFAULT_TIME_STEP_S = 5e-4


class _Strict(BaseModel):
    # strict: no "33" -> 33.0, true -> 1.0 or 1 -> true (an int is still a valid float)
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class BridgeConfig(_Strict):
    """The ``[bridge]`` table: span (m), E I (N m^2), mass per length (kg/m), elements, Rayleigh
    damping ratio on modes 1-2, optional EI factor per element; the paper's §3.1 bridge by
    default. :meth:`build` gives the :class:`~pedsense.model.Footbridge`."""

    length_m: Positive = 33.0
    flexural_rigidity_Nm2: Positive = 1.389e9
    mass_per_length_kgm: Positive = 224.0
    elements: Annotated[int, Field(ge=2, le=MAX_ELEMENTS)] = 10
    damping_ratio: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False)] = 0.0
    element_stiffness_factors: list[Positive] | None = None

    @model_validator(mode="after")
    def _physical(self) -> BridgeConfig:
        self.build()  # the model's physical-range checks (cheap: no eigen-solve)
        return self

    def build(self) -> Footbridge:
        """The :class:`~pedsense.model.Footbridge` this table describes."""
        f = tuple(self.element_stiffness_factors) if self.element_stiffness_factors else None
        return Footbridge(
            self.length_m,
            self.flexural_rigidity_Nm2,
            self.mass_per_length_kgm,
            self.elements,
            self.damping_ratio,
            f,
        )


class AmbientConfig(_Strict):
    """The ``[ambient]`` table: standard deviation (N) of the N(0, sigma^2) force on every
    vertical DOF, held over each output sample (paper §3.2), and its random seed."""

    force_std_N: NonNegative = 1.0
    seed: Annotated[int, Field(ge=0)] = 0


class NoiseConfig(_Strict):
    """The ``[noise]`` table: measurement noise ``level`` (Eq. 10, a fraction of the signal's
    standard deviation: 0.05 = 5 %; 0 = none) and its random seed."""

    level: NonNegative = 0.0
    seed: Annotated[int, Field(ge=0)] = 1


class SimulationConfig(_Strict):
    """The ``[simulation]`` table: ``duration_s`` (optional with walkers: until the last one
    leaves), output ``sample_rate_hz``, ``solver`` (``"coupled"`` or the paper's
    ``"iterative"``), integration ``time_step_s`` (default <= 0.5 ms), Newmark beta and gamma,
    the iterative solver's ``tolerance_N``, ``relative_tolerance`` and ``max_iterations``,
    ``stations_m`` (deck points whose response is recorded, m from the left support) and
    ``anti_alias`` (low-pass before sampling at the output rate)."""

    duration_s: Positive | None = None
    sample_rate_hz: Annotated[float, Field(allow_inf_nan=False)] = 100.0
    solver: Literal["coupled", "iterative"] = "coupled"
    time_step_s: Positive | None = None
    newmark_beta: Annotated[float, Field(gt=0, le=0.5)] = 0.25
    newmark_gamma: Annotated[float, Field(ge=0.5, le=1.0)] = 0.5
    tolerance_N: Positive = 1e-2
    relative_tolerance: NonNegative = 0.0
    max_iterations: Annotated[int, Field(ge=1, le=10000)] = 100
    stations_m: list[NonNegative] = Field(default_factory=list)
    # low-pass before sampling at the phone rate (True), or point-sample (False, as the paper)
    anti_alias: bool = True

    @field_validator("sample_rate_hz")
    @classmethod
    def _phone_rate(cls, v: float) -> float:
        if not MIN_SAMPLE_RATE_HZ <= v <= MAX_SAMPLE_RATE_HZ:
            raise ValueError(f"{v:g} Hz is outside {MIN_SAMPLE_RATE_HZ:g} to "
                             f"{MAX_SAMPLE_RATE_HZ:g} Hz, the phone rates pedsense reads back")
        return v


class _PedestrianBase(_Strict):
    mass_kg: Annotated[float, Field(ge=PEDESTRIAN_MASS_RANGE_KG[0], le=PEDESTRIAN_MASS_RANGE_KG[1],
                                    allow_inf_nan=False)] = 60.0
    label: str | None = None


class StandingConfig(_PedestrianBase):
    """A ``[[pedestrians]]`` entry with ``activity = "standing"``: body ``mass_kg`` (Eq. 1 gives
    the model), ``position_m`` from the left support, optional ``label``."""

    activity: Literal["standing"]
    position_m: NonNegative = 9.9


class JumpingConfig(_PedestrianBase):
    """A ``[[pedestrians]]`` entry with ``activity = "jumping"``: ``mass_kg``, ``position_m``,
    ``jumps`` cycles of Eq. (2) at ``jumping_hz`` from ``jump_start_s`` (s), then standing."""

    activity: Literal["jumping"]
    position_m: NonNegative = 9.9
    jump_start_s: NonNegative = 0.0
    jumps: Annotated[int, Field(ge=0, le=100000)] = 1
    jumping_hz: Annotated[float, Field(ge=JUMPING_RANGE_HZ[0], le=JUMPING_RANGE_HZ[1])] = \
        1 / JUMP_CYCLE_S


class WalkingConfig(_PedestrianBase):
    """A ``[[pedestrians]]`` entry with ``activity = "walking"``: ``mass_kg``, a ``gait`` of
    Table 2 (``"slow"``, ``"normal"``, ``"fast"``, ``"jog"``) or both ``pacing_hz`` and
    ``speed_mps``, ``start_time_s`` (when they step on, s), ``start_m`` (default: the support
    they walk from), ``direction`` (1 left to right, -1 back) and ``force_harmonics`` (Eq. 4's
    ``[alpha_i, phi_i]`` pairs)."""

    activity: Literal["walking"]
    gait: Literal["slow", "normal", "fast", "jog"] | None = None
    pacing_hz: Annotated[float, Field(ge=PACING_RANGE_HZ[0], le=PACING_RANGE_HZ[1])] | None = None
    speed_mps: Annotated[float, Field(ge=SPEED_RANGE_MPS[0], le=SPEED_RANGE_MPS[1])] | None = None
    start_time_s: NonNegative = 0.0
    start_m: NonNegative | None = None
    direction: Literal[1, -1] = 1
    # Eq. (4) harmonics as [alpha_i, phi_i] pairs; [] leaves only the static weight M g
    # (a pair may be a list, as TOML and JSON give it; its numbers are still strict)
    force_harmonics: list[Annotated[tuple[Annotated[float, Field(ge=0, le=2)], float],
                                    Strict(False)]] = Field(
        default_factory=lambda: [tuple(h) for h in WALKING_HARMONICS]
    )

    @field_validator("direction", mode="before")
    @classmethod
    def _direction_not_bool(cls, v: Any) -> Any:
        if isinstance(v, bool):  # a Literal[1, -1] takes true for 1, even when strict
            raise ValueError(f"Input should be 1 or -1, got {_toml_repr(v)}")
        return v

    @model_validator(mode="after")
    def _gait_or_rates(self) -> WalkingConfig:
        if self.gait is None and (self.pacing_hz is None or self.speed_mps is None):
            if self.pacing_hz is None and self.speed_mps is None:
                object.__setattr__(self, "gait", "normal")
            else:
                raise ValueError("give both pacing_hz and speed_mps, or a gait")
        return self

    @property
    def resolved_pacing_hz(self) -> float:
        return self.pacing_hz if self.pacing_hz is not None else GAITS[self.gait].pacing_hz

    @property
    def resolved_speed_mps(self) -> float:
        return self.speed_mps if self.speed_mps is not None else GAITS[self.gait].speed_mps


PedestrianConfig = Annotated[
    StandingConfig | JumpingConfig | WalkingConfig, Field(discriminator="activity")
]


class Scenario(_Strict):
    """A complete, validated simulation request.

    Fields: ``bridge`` (:class:`BridgeConfig`), ``ambient`` (:class:`AmbientConfig`), ``noise``
    (:class:`NoiseConfig`), ``simulation`` (:class:`SimulationConfig`) and ``pedestrians``, a
    list of :class:`StandingConfig`, :class:`JumpingConfig` or :class:`WalkingConfig` told
    apart by ``activity``; each one defaults to the paper's §3 values. The layout is that of a
    scenario TOML file (``docs/simulation.md``).

    Build one with :meth:`from_dict` (a dict in that layout) or :meth:`from_toml`: a mistake
    is then one :class:`~pedsense.errors.InputError` naming the key
    (``scenario: pedestrians[0].mass: unknown key; did you mean mass_kg?``). ``Scenario(**d)`` and
    ``Scenario(bridge={...}, pedestrians=[...])`` accept the same values but raise pydantic's
    multi-line ``ValidationError``.
    """

    bridge: BridgeConfig = Field(default_factory=BridgeConfig)
    ambient: AmbientConfig = Field(default_factory=AmbientConfig)
    noise: NoiseConfig = Field(default_factory=NoiseConfig)
    simulation: SimulationConfig = Field(default_factory=SimulationConfig)
    pedestrians: list[PedestrianConfig] = Field(default_factory=list)

    @model_validator(mode="after")
    def _consistency(self) -> Scenario:
        span = self.bridge.length_m
        for i, p in enumerate(self.pedestrians):
            pos = getattr(p, "position_m", None)
            if pos is not None and pos > span:
                raise ValueError(f"pedestrians[{i}].position_m = {pos} m is off the {span} m span")
            if isinstance(p, WalkingConfig) and p.start_m is not None and p.start_m > span:
                raise ValueError(f"pedestrians[{i}].start_m = {p.start_m} m is off the {span} m span")
            if isinstance(p, StandingConfig) and pos in (0.0, span):
                raise ValueError(f"pedestrians[{i}].position_m = {pos} m is on a support, where a "
                                 "standing person's phone feels no bridge motion (every sample 0)")
            if isinstance(p, WalkingConfig):
                try:  # Eq. (3) has no positive mass or stiffness for light, fast walkers
                    walking_coefficients(p.mass_kg, p.resolved_pacing_hz)
                except InputError as exc:
                    raise ValueError(f"pedestrians[{i}]: {exc}") from None
            end = self.simulation.duration_s
            if end is not None and isinstance(p, WalkingConfig) and p.start_time_s >= end:
                raise ValueError(f"pedestrians[{i}].start_time_s = {p.start_time_s:g} s is not "
                                 f"before the record ends (simulation.duration_s = {end:g} s)")
            if (end is not None and isinstance(p, JumpingConfig) and p.jumps > 0
                    and p.jump_start_s >= end):
                raise ValueError(f"pedestrians[{i}].jump_start_s = {p.jump_start_s:g} s is not "
                                 f"before the record ends (simulation.duration_s = {end:g} s)")
        for s in self.simulation.stations_m:
            if s > span:
                raise ValueError(f"simulation.stations_m has {s} m, off the {span} m span")
        if self.simulation.duration_s is None and not any(
            isinstance(p, WalkingConfig) for p in self.pedestrians
        ):
            raise ValueError("simulation.duration_s is required when no pedestrian walks")
        dt_out = 1.0 / self.simulation.sample_rate_hz
        duration = self.resolved_duration_s()
        if duration * self.simulation.sample_rate_hz < 2:
            raise ValueError(
                f"simulation.sample_rate_hz = {self.simulation.sample_rate_hz:g} Hz cannot resolve "
                f"a {duration:g} s record (fewer than 2 samples)"
            )
        if self.simulation.time_step_s is not None and self.simulation.time_step_s > dt_out * (1 + 1e-9):
            raise ValueError(
                f"simulation.time_step_s = {self.simulation.time_step_s} s is longer than the "
                f"output interval {dt_out} s"
            )
        self._check_size(duration)
        self._check_newmark_stability()
        return self

    def _stable_step_limit_s(self) -> float:
        """The longest stable integration step: ``inf`` for an unconditionally stable Newmark rule
        (2 beta >= gamma, the default), else the limit set by the model's highest mode
        (:mod:`pedsense.simulate.newmark`)."""
        from pedsense.model.pedestrians import standing_sdof, walking_sdof
        from pedsense.simulate.newmark import highest_omega_rad_s, stable_time_step_s

        sim = self.simulation
        if 2 * sim.newmark_beta >= sim.newmark_gamma:
            return math.inf
        models = [walking_sdof(p.mass_kg, p.resolved_pacing_hz) if isinstance(p, WalkingConfig)
                  else standing_sdof(p.mass_kg) for p in self.pedestrians]
        return stable_time_step_s(sim.newmark_beta, sim.newmark_gamma,
                                  highest_omega_rad_s(self.bridge.build(), models))

    def _check_newmark_stability(self) -> None:
        """Refuse a conditionally stable Newmark rule (2 beta < gamma) at a ``time_step_s`` too
        long for the model's highest mode: the response would grow to inf and NaN."""
        from pedsense.simulate.newmark import critical_omega_dt, newmark_instability

        sim = self.simulation
        if sim.time_step_s is None or 2 * sim.newmark_beta >= sim.newmark_gamma:
            return  # the default step is chosen stable; average acceleration is always stable
        dt, _ = self.resolved_time_step_s()
        limit = self._stable_step_limit_s()
        if dt >= limit:
            omega = critical_omega_dt(sim.newmark_beta, sim.newmark_gamma) / limit
            why = newmark_instability(dt, sim.newmark_beta, sim.newmark_gamma, omega)
            raise ValueError(f"simulation.time_step_s: {why}; shorten it (or leave it out for a "
                             "stable default), or set newmark_beta >= newmark_gamma / 2 = "
                             f"{sim.newmark_gamma / 2:g}, stable at any step")

    def _check_size(self, duration: float) -> None:
        """Refuse a record too long (or a step too short) to hold in memory."""
        dt, _ = self.resolved_time_step_s()
        bodies = max(1, len(self.pedestrians))
        samples = duration / dt * bodies  # float: inf for absurd requests
        if not samples <= MAX_STEP_SAMPLES:
            how = "" if self.simulation.duration_s is not None else " (until the last walker leaves)"
            raise ValueError(
                f"simulation: {duration:.4g} s{how} at a {dt:.3g} s integration step for "
                f"{bodies} pedestrian(s) is {samples:.3g} step samples, more than the limit of "
                f"{MAX_STEP_SAMPLES:,}; shorten simulation.duration_s or lengthen "
                "simulation.time_step_s"
            )

    # ------------------------------------------------------------------ loading
    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "scenario") -> Scenario:
        """Validate ``data`` (the TOML layout as a dict); :class:`InputError` names the first
        bad key, prefixed by ``source``."""
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise InputError(f"{source}: {_first_error(exc)}") from None

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        """Read and validate a scenario TOML file (:class:`InputError` naming the file and key)."""
        path = Path(path)
        try:
            # utf-8-sig: a byte-order mark (Windows editors write one) is no TOML statement
            text = path.read_text(encoding="utf-8-sig")
        except FileNotFoundError:
            raise InputError(f"{path}: no such scenario file") from None
        except UnicodeDecodeError:
            raise InputError(f"{path}: not a text (TOML) file") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"{path}: invalid TOML ({exc})") from None
        return cls.from_dict(data, source=str(path))

    def to_dict(self) -> dict[str, Any]:
        """The scenario in the TOML layout, JSON-ready (unset optional keys left out)."""
        return self.model_dump(mode="json", exclude_none=True)

    # ------------------------------------------------------------------ derived
    def resolved_duration_s(self) -> float:
        """The requested duration, or for walkers the time the last one leaves the span."""
        if self.simulation.duration_s is not None:
            return self.simulation.duration_s
        span = self.bridge.length_m
        ends = []
        for p in self.pedestrians:
            if isinstance(p, WalkingConfig):
                start = p.start_m if p.start_m is not None else (0.0 if p.direction == 1 else span)
                dist = (span - start) if p.direction == 1 else start
                ends.append(p.start_time_s + dist / p.resolved_speed_mps)
        return max(ends)

    def resolved_time_step_s(self) -> tuple[float, int]:
        """Integration step and sub-steps per output sample.

        Default: the largest step <= 0.5 ms that divides the output interval.
        Newmark's average-acceleration rule shifts a mode at f to
        arctan(pi f dt) / (pi dt): at 0.5 ms a 32 Hz mode reads 0.08 % low
        (at 10 ms it would read 25 Hz), so 0.5 ms keeps every mode below a
        100 Hz phone's Nyquist accurate to better than a tenth of a percent.
        With a conditionally stable rule (2 beta < gamma, e.g. beta = 1/6) the default is
        also at most 90 % of the stable limit set by the model's highest mode
        (0.30 ms for the paper's bridge at beta = 1/6, so 0.27 ms there).
        """
        dt_out = 1.0 / self.simulation.sample_rate_hz
        target = self.simulation.time_step_s or min(DEFAULT_TIME_STEP_S,
                                                     0.9 * self._stable_step_limit_s())
        sub = max(1, math.ceil(dt_out / target - 1e-9))
        return dt_out / sub, sub


def _key_advice(loc: tuple) -> str:
    """For an unknown key at ``loc``: the nearest valid key of its table ("; did you mean
    mass_kg?"), else the valid keys."""
    import difflib

    names = [x for x in loc if isinstance(x, str)]
    sections = {"bridge": BridgeConfig, "ambient": AmbientConfig, "noise": NoiseConfig,
                "simulation": SimulationConfig}
    activities = {"standing": StandingConfig, "jumping": JumpingConfig, "walking": WalkingConfig}
    if len(names) == 1:
        model = Scenario
    elif names[0] in sections:
        model = sections[names[0]]
    elif names[0] == "pedestrians" and len(names) == 3 and names[1] in activities:
        model = activities[names[1]]
    else:
        return ""
    valid = sorted(model.model_fields)
    near = difflib.get_close_matches(names[-1], valid, n=1, cutoff=0.6)
    if near:
        return f"; did you mean {near[0]}?"
    return f" (valid: {', '.join(valid)})"


def _first_error(exc: ValidationError) -> str:
    """One line naming the offending key, e.g. ``pedestrians[0].mass_kg: ...``."""
    err = exc.errors()[0]
    parts: list[str] = []
    for x in err["loc"]:
        if isinstance(x, int):
            parts[-1] = f"{parts[-1]}[{x}]" if parts else f"[{x}]"
        elif x in {"standing", "jumping", "walking"} and parts and parts[-1].startswith("pedestrians"):
            continue
        else:
            parts.append(str(x))
    loc = ".".join(parts)
    msg = err["msg"]
    if err["type"] in _TYPE_ERRORS:
        msg = f"{msg}, got {_toml_repr(err['input'])}"
    if err["type"] == "extra_forbidden":
        msg = "unknown key" + _key_advice(err["loc"])
    if err["type"] == "union_tag_invalid" and isinstance(err.get("input"), dict):
        act = err["input"].get("activity")
        msg = f"unknown activity {act!r} (standing, jumping or walking)"
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    if not loc or msg.startswith(f"{loc}.") or msg.startswith(f"{loc}:"):
        return msg  # the message names the key itself
    return f"{loc}: {msg}"


#: pydantic's errors for a value of the wrong type (strict mode: no coercion)
_TYPE_ERRORS = {"float_type", "int_type", "bool_type", "string_type", "list_type",
                "tuple_type", "model_type", "dict_type"}


def _toml_repr(value: Any) -> str:
    """A value as the scenario file spells it (``true``, ``the string '33'``, ``a table``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list | tuple):
        return "a list"
    return repr(value)
