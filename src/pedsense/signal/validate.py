"""Validation beyond the paper: random scenarios, identification run blind, success rates by activity.

Each case draws a footbridge (f_b1 1.5-8 Hz, span 15-50 m, mass 150-600 kg/m,
damping 0-2 %), one pedestrian (45-100 kg; standing or jumping at a position
away from the nodes of modes 1-2, or walking one crossing at one of the four
gaits of the paper's Table 2), measurement noise 0-10 % (paper Eq. 10), and
simulates it with :func:`pedsense.simulate.simulate`. Identification is then run

* **blind**: no hints at all (the record's metadata is ignored);
* **hinted**: activity, mass, position/speed, span and the bridge's mass per
  length are given, so the empty-bridge frequency can be estimated.

Success (docs/identification.md, "Validation on random scenarios"): the lowest
identified bridge frequency within 1 % of the empty-bridge f_b1; f_b2 counts where it
lies below 80 % of Nyquist and is hit when some identified bridge frequency lies within
1 % of it.

This module imports the simulator (a lower layer); :func:`identify` does not.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

GAIT_NAMES = ("slow", "normal", "fast", "jog")
#: A blind lowest mode with a noise p-value below this counts as "confident" in the summary.
CONFIDENT_NOISE_P = 0.01
ACTIVITY_CYCLE = ("standing", "jumping", "walking")


@dataclass(frozen=True)
class CaseResult:
    """Outcome of one validation case (JSON-ready through :meth:`to_dict`)."""

    case: int
    activity: str
    params: dict[str, Any]
    true_f1_hz: float
    true_f2_hz: float
    coupled_f1_hz: float | None
    blind_f1_hz: float | None
    hinted_f1_hz: float | None
    f2_considered: bool
    f2_hit: bool
    blind_pacing_hz: float | None
    coupled_damping_ratio: float | None = None
    duration_s: float | None = None
    #: noise p-value of the blind lowest mode (:attr:`BridgeMode.noise_p_value`)
    blind_f1_noise_p: float | None = None
    #: standing/jumping only: identification told the activity, the span and the bridge's
    #: mass per length, not the person's mass or position (a prior stands in for them)
    bridge_mass_f1_hz: float | None = None

    @property
    def blind_error_pct(self) -> float:
        if self.blind_f1_hz is None:
            return float("inf")
        return 100.0 * (self.blind_f1_hz - self.true_f1_hz) / self.true_f1_hz

    @property
    def hinted_error_pct(self) -> float:
        if self.hinted_f1_hz is None:
            return float("inf")
        return 100.0 * (self.hinted_f1_hz - self.true_f1_hz) / self.true_f1_hz

    def ceiling(self, *, hinted: bool) -> float | None:
        """Best success probability any unbiased estimator can have on this case.

        The output-only variance floor of a single-mode frequency estimate
        (GUIDE.md section 4), sigma/f = sqrt(xi / (2 pi f T)) with the mode's
        damping ratio xi, frequency f and record length T, around the coupled
        frequency (fixed pedestrians: the coupled eigenvalue, pedestrian damping
        included; walkers: the crossing-mean coupled frequency and the bridge's
        own damping, the walker's added damping left out). Blind, the record
        holds the coupled frequency, so the pedestrian's mass shift counts
        against the 1 % window; hinted, it is corrected. Measurement noise, the
        moving sensor's envelope and the pacing lines are left out: an upper
        bound.
        """
        if self.coupled_f1_hz is None:
            return None
        fc = self.coupled_f1_hz
        shift = 0.0 if hinted else (fc - self.true_f1_hz) / self.true_f1_hz
        if self.coupled_damping_ratio is None or not self.duration_s:
            return float(abs(shift) <= 0.01)
        from scipy.stats import norm

        sig = float(np.sqrt(max(self.coupled_damping_ratio, 0.0) / (2 * np.pi * fc * self.duration_s)))
        if sig == 0.0:
            return float(abs(shift) <= 0.01)
        return float(norm.cdf((0.01 - shift) / sig) - norm.cdf((-0.01 - shift) / sig))

    @property
    def blind_success(self) -> bool:
        return abs(self.blind_error_pct) <= 1.0

    @property
    def hinted_success(self) -> bool:
        return abs(self.hinted_error_pct) <= 1.0

    @property
    def bridge_mass_success(self) -> bool | None:
        """f_b1 within 1 % with only the bridge's mass known (None: not run, a walker)."""
        if self.activity == "walking":
            return None
        if self.bridge_mass_f1_hz is None:
            return False
        return abs(self.bridge_mass_f1_hz / self.true_f1_hz - 1.0) <= 0.01

    def to_dict(self) -> dict[str, Any]:
        return {
            "case": self.case, "activity": self.activity, "params": self.params,
            "true_f1_hz": self.true_f1_hz, "true_f2_hz": self.true_f2_hz,
            "coupled_f1_hz": self.coupled_f1_hz, "blind_f1_hz": self.blind_f1_hz,
            "hinted_f1_hz": self.hinted_f1_hz, "blind_error_pct": _finite(self.blind_error_pct),
            "hinted_error_pct": _finite(self.hinted_error_pct),
            "blind_success": self.blind_success, "hinted_success": self.hinted_success,
            "f2_considered": self.f2_considered, "f2_hit": self.f2_hit,
            "blind_pacing_hz": self.blind_pacing_hz,
            "coupled_damping_ratio": self.coupled_damping_ratio,
            "blind_f1_noise_p": self.blind_f1_noise_p,
            "bridge_mass_f1_hz": self.bridge_mass_f1_hz,
            "bridge_mass_success": self.bridge_mass_success,
            "blind_ceiling": self.ceiling(hinted=False),
            "hinted_ceiling": self.ceiling(hinted=True),
        }


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) and x < _MISSED else None


#: Stand-in error for a missed f_b1 so percentiles stay defined (reported as None).
_MISSED = 1e6


def _pct(values: np.ndarray, q: float) -> float:
    return float(np.percentile(np.minimum(values, _MISSED), q, method="higher"))


#: The random bridges' ranges: f_b1 (Hz), span (m), mass per length (kg/m), damping ratio.
F1_RANGE_HZ = (1.5, 8.0)
SPAN_RANGE_M = (15.0, 50.0)
MASS_PER_LENGTH_RANGE_KGM = (150.0, 600.0)
DAMPING_RANGE = (0.0, 0.02)


def draw_bridge_geometry(rng: np.random.Generator) -> dict[str, Any]:
    """A random bridge's span, flexural rigidity and mass per length (10 elements), drawn in
    that order: f_b1, span, mass per length (EI from the simply supported closed form). The
    damping ratio is drawn by the caller (``DAMPING_RANGE``), where its draw order demands."""
    f1 = float(rng.uniform(*F1_RANGE_HZ))
    span = float(rng.uniform(*SPAN_RANGE_M))
    mb = float(rng.uniform(*MASS_PER_LENGTH_RANGE_KGM))
    ei = mb * (2.0 * f1 * span**2 / np.pi) ** 2  # simply supported: f1 = pi/(2 L^2) sqrt(EI/m)
    return {"length_m": span, "flexural_rigidity_Nm2": ei, "mass_per_length_kgm": mb,
            "elements": 10}


def scenario_hints(scenario: dict[str, Any], speed_mps: float | None) -> dict[str, Any]:
    """What a deployment could tell :func:`pedsense.signal.identify` about a one-pedestrian
    scenario: activity, span, the person's mass and the bridge's mass per length, and the
    walker's speed (``speed_mps``) or the fixed person's position."""
    ped = scenario["pedestrians"][0]
    br = scenario["bridge"]
    hints: dict[str, Any] = {"activity": ped["activity"], "span_m": br["length_m"],
                             "pedestrian_mass_kg": ped["mass_kg"],
                             "bridge_mass_per_length_kgm": br["mass_per_length_kgm"]}
    if ped["activity"] == "walking":
        hints["speed_mps"] = speed_mps
    else:
        hints["position_m"] = ped["position_m"]
    return hints


def draw_case(seed: int, case: int) -> dict[str, Any]:
    """Parameters of case ``case`` of a run seeded ``seed`` (independent of worker scheduling)."""
    rng = np.random.default_rng([seed, case])
    activity = ACTIVITY_CYCLE[case % 3]
    bridge = draw_bridge_geometry(rng)
    span = bridge["length_m"]
    ped: dict[str, Any] = {"activity": activity, "mass_kg": float(rng.uniform(45.0, 100.0))}
    duration: float | None = None
    if activity == "walking":
        ped["gait"] = GAIT_NAMES[int(rng.integers(4))]
    else:
        # away from the nodes of modes 1 and 2 (supports, midspan)
        u = float(rng.uniform(0.15, 0.42))
        ped["position_m"] = span * (u if rng.random() < 0.5 else 1.0 - u)
        duration = float(rng.uniform(15.0, 40.0))
    sim: dict[str, Any] = {"sample_rate_hz": 100.0, "solver": "coupled"}
    if duration is not None:
        sim["duration_s"] = duration
    return {
        "bridge": {**bridge, "damping_ratio": float(rng.uniform(*DAMPING_RANGE))},
        "ambient": {"force_std_N": 1.0, "seed": int(rng.integers(0, 2**31 - 1))},
        "simulation": sim,
        "pedestrians": [ped],
        "noise": {"level": float(rng.uniform(0.0, 0.10)), "seed": int(rng.integers(0, 2**31 - 1))},
    }


def run_case(seed: int, case: int) -> CaseResult:
    """Simulate case ``case`` and identify it blind and hinted."""
    from pedsense.signal.identify import identify
    from pedsense.simulate import Scenario, simulate

    d = draw_case(seed, case)
    sim = simulate(Scenario.from_dict(d))
    rec = sim.recording(0)
    truth = sim.truth
    f_true = truth["bridge_frequencies_hz"]
    coupled = truth.get("coupled_frequencies_hz")
    ped = d["pedestrians"][0]
    blind = identify(rec, use_metadata=False)
    hinted = identify(rec, use_metadata=False, **scenario_hints(d, rec.metadata.get("speed_mps")))
    bridge_mass_f1: float | None = None
    if ped["activity"] != "walking":
        # what a deployment with the bridge's drawings knows: no mass, no position
        known = identify(rec, use_metadata=False, activity=ped["activity"],
                         span_m=d["bridge"]["length_m"],
                         bridge_mass_per_length_kgm=d["bridge"]["mass_per_length_kgm"])
        kf = known.empty_bridge_frequencies_hz or known.bridge_frequencies_hz
        bridge_mass_f1 = float(kf[0]) if kf else None
    bf = blind.bridge_frequencies_hz
    hf = (hinted.empty_bridge_frequencies_hz or hinted.bridge_frequencies_hz)
    coupled_damping = (None if not truth.get("coupled_damping_ratios")
                       else float(truth["coupled_damping_ratios"][0]))
    if ped["activity"] == "walking":
        # a walker has no fixed coupled system: its crossing-averaged coupled frequency
        from pedsense.model import Footbridge, walking_sdof
        from pedsense.model.coupled_modes import crossing_frequencies_hz

        pacing = float(truth["pedestrians"][0]["pacing_hz"])
        coupled = [float(f) for f in crossing_frequencies_hz(
            Footbridge(**d["bridge"]), walking_sdof(ped["mass_kg"], pacing), 1)]
        # the bridge's own damping: the walker's added damping is left out (an upper bound)
        coupled_damping = float(truth["modal_damping_ratios"][0])
    nyq = 0.5 * rec.sample_rate_hz
    f2 = float(f_true[1])
    f2_considered = f2 < 0.8 * nyq
    f2_hit = f2_considered and any(abs(f - f2) <= 0.01 * f2 for f in bf)
    params = {
        "activity": ped["activity"], "f_b1_hz": float(f_true[0]),
        "span_m": d["bridge"]["length_m"], "mass_per_length_kgm": d["bridge"]["mass_per_length_kgm"],
        "damping_ratio": d["bridge"]["damping_ratio"], "noise_level": d["noise"]["level"],
        "pedestrian_mass_kg": ped["mass_kg"], "position_m": ped.get("position_m"),
        "gait": ped.get("gait"), "duration_s": rec.duration_s,
    }
    return CaseResult(
        case=case, activity=ped["activity"], params=params,
        true_f1_hz=float(f_true[0]), true_f2_hz=f2,
        coupled_f1_hz=None if not coupled else float(coupled[0]),
        blind_f1_hz=float(bf[0]) if bf else None,
        hinted_f1_hz=float(hf[0]) if hf else None,
        f2_considered=bool(f2_considered), f2_hit=bool(f2_hit),
        blind_pacing_hz=blind.pacing_hz,
        coupled_damping_ratio=coupled_damping,
        duration_s=rec.duration_s,
        blind_f1_noise_p=blind.modes[0].noise_p_value if blind.modes else None,
        bridge_mass_f1_hz=bridge_mass_f1,
    )


def summarize(results: list[CaseResult]) -> dict[str, Any]:
    """Success rates and error percentiles by activity (and overall)."""
    out: dict[str, Any] = {}
    groups = {a: [r for r in results if r.activity == a] for a in ACTIVITY_CYCLE}
    groups["all"] = list(results)
    for name, rs in groups.items():
        if not rs:
            continue
        be = np.array([abs(r.blind_error_pct) for r in rs])
        he = np.array([abs(r.hinted_error_pct) for r in rs])
        f2 = [r for r in rs if r.f2_considered]
        cb = [c for r in rs if (c := r.ceiling(hinted=False)) is not None]
        ch = [c for r in rs if (c := r.ceiling(hinted=True)) is not None]
        sure = [r for r in rs if r.blind_f1_noise_p is not None
                and r.blind_f1_noise_p < CONFIDENT_NOISE_P]
        bm = [ok for r in rs if (ok := r.bridge_mass_success) is not None]
        out[name] = {
            "n": len(rs),
            "blind_f1_success": float(np.mean([r.blind_success for r in rs])),
            "hinted_f1_success": float(np.mean([r.hinted_success for r in rs])),
            # standing/jumping: activity, span and bridge mass given, the person's mass and
            # position from a prior (None for walkers)
            "bridge_mass_f1_success": float(np.mean(bm)) if bm else None,
            "bridge_mass_cases": len(bm),
            "blind_f1_median_abs_error_pct": _finite(_pct(be, 50)),
            "blind_f1_p95_abs_error_pct": _finite(_pct(be, 95)),
            "hinted_f1_median_abs_error_pct": _finite(_pct(he, 50)),
            "f2_considered": len(f2),
            "f2_success": float(np.mean([r.f2_hit for r in f2])) if f2 else None,
            # expected success of an ideal estimator over the fixed-pedestrian cases
            "blind_f1_ceiling": float(np.mean(cb)) if cb else None,
            "hinted_f1_ceiling": float(np.mean(ch)) if ch else None,
            "ceiling_cases": len(cb),
            # the blind lowest mode is unlikely to be noise: how often is it f_b1?
            "confident_cases": len(sure),
            "confident_f1_success": (float(np.mean([r.blind_success for r in sure]))
                                     if sure else None),
        }
    return out


def validate(
    cases: int,
    seed: int,
    *,
    workers: int | None = None,
    progress: Callable[[CaseResult], None] | None = None,
) -> tuple[list[CaseResult], dict[str, Any]]:
    """Run ``cases`` random cases (in parallel on local cores) and summarise them.

    ``progress`` is called in the parent process after each finished case.
    """
    from pedsense.errors import InputError

    if cases < 1:
        raise InputError(f"cases must be at least 1, got {cases}")
    if seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed}")
    results: list[CaseResult] = []
    if workers == 1:
        for i in range(cases):
            r = run_case(seed, i)
            results.append(r)
            if progress:
                progress(r)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futs = [pool.submit(run_case, seed, i) for i in range(cases)]
            for fut in as_completed(futs):
                r = fut.result()
                results.append(r)
                if progress:
                    progress(r)
    results.sort(key=lambda r: r.case)
    return results, summarize(results)
