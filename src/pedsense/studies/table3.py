"""Table 3: the first three bridge frequencies identified from the pedestrian's response.

Three scenarios of §3 (standing, a single jump, a normal-gait crossing), each
identified with the paper's method (FFT bin of a Hann spectrum) and with
pedsense's estimator, over one seed (the table) and over many ambient seeds
(the table is one random realisation; GUIDE §4).

Two set-up details are inferred from the paper's own numbers, not guessed:

* Walking record length: 3.544 and 14.357 Hz are bins 78 and 316 of a
  2201-sample record (t = 0 ... 22 s inclusive, Δf = 1/22.01 Hz), and 32.235 Hz
  is the midpoint of bins 709 and 710; standing/jumping values are bins of a
  2200-sample record (78/22, 315/22, 709/22). So walking uses 22.01 s.
* Integration step: the paper's f_b3 reads 0.39 % low, which is the Newmark
  period elongation at Δt = 1 ms (−0.34 % at 32 Hz, GUIDE §5). Table 3 uses a
  1 ms step by default; ``time_step_s=5e-4`` (pedsense's default) is reported
  beside it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from pedsense.model import Footbridge, walking_sdof
from pedsense.model.coupled_modes import crossing_frequencies_hz
from pedsense.simulate import Scenario, Simulation, simulate
from pedsense.studies import paper
from pedsense.studies.methods import (
    error_pct,
    newmark_apparent_hz,
    paper_method,
    pedsense_estimate,
)
from pedsense.studies.scenarios import ACTIVITIES, paper_scenario_dict

#: the paper's Table 3 integration step, inferred from its f_b3 (see module docstring)
PAPER_TIME_STEP_S = 1e-3
#: the paper's walking record: 2201 samples (t = 0 ... 22 s inclusive)
WALKING_DURATION_S = 22.01


def table3_scenario(activity: str, seed: int = 0, time_step_s: float = PAPER_TIME_STEP_S) -> Scenario:
    """The §3 scenario for ``activity`` as used for Table 3."""
    d = paper_scenario_dict(
        activity,  # type: ignore[arg-type]
        seed=seed,
        duration_s=WALKING_DURATION_S if activity == "walking" else paper.DURATION_S,
    )
    d["simulation"]["time_step_s"] = time_step_s
    return Scenario.from_dict(d, source=f"table3 {activity}")


def walking_coupled_reference_hz(scenario: Scenario, n_points: int = 65) -> list[float]:
    """Coupled frequencies of a walker averaged over its crossing, weighted by φ_n(x)².

    A moving pedestrian has no single coupled frequency; this is what the
    phone sees on average (each position contributes in proportion to the
    mode's energy there).
    """
    p = scenario.pedestrians[0]
    b = scenario.bridge
    return list(_walking_reference(
        (b.length_m, b.flexural_rigidity_Nm2, b.mass_per_length_kgm, b.elements, b.damping_ratio),
        p.mass_kg, p.resolved_pacing_hz, n_points))  # type: ignore[union-attr]


@lru_cache(maxsize=64)
def _walking_reference(bridge_args: tuple, mass_kg: float, pacing_hz: float,
                       n_points: int) -> tuple[float, ...]:
    bridge = Footbridge(*bridge_args)
    return tuple(float(f) for f in crossing_frequencies_hz(
        bridge, walking_sdof(mass_kg, pacing_hz), 3, n_points))


@dataclass(frozen=True)
class ScenarioResult:
    """Table 3 row: one scenario, one seed."""

    name: str
    seed: int
    true_hz: list[float]
    coupled_hz: list[float]
    paper_method_hz: list[float | None]
    pedsense_hz: list[float | None]
    pedsense_all_hz: list[float]
    resolution_hz: float
    n_samples: int

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "seed": self.seed,
            "paper_method_hz": self.paper_method_hz,
            "pedsense_hz": self.pedsense_hz,
            "true_hz": self.true_hz,
            "coupled_hz": self.coupled_hz,
            "paper_hz": list(paper.TABLE3_HZ[self.name]),
            "paper_method_error_pct": [error_pct(e, t) for e, t in zip(self.paper_method_hz, self.true_hz, strict=True)],
            "pedsense_error_pct": [error_pct(e, t) for e, t in zip(self.pedsense_hz, self.true_hz, strict=True)],
            "pedsense_fb1_error_vs_coupled_pct": error_pct(self.pedsense_hz[0], self.coupled_hz[0]),
            "pedsense_all_hz": self.pedsense_all_hz,
            "resolution_hz": self.resolution_hz,
            "n_samples": self.n_samples,
            "within_one_bin_of_paper": within_one_bin(self.paper_method_hz, paper.TABLE3_HZ[self.name],
                                                      self.resolution_hz),
        }


def within_one_bin(estimates: list[float | None], reference: tuple[float, ...], resolution_hz: float,
                   printed_decimals: int = 3) -> list[bool]:
    """|estimate − reference| ≤ Δf (plus half the last printed digit of the paper's value)."""
    tol = resolution_hz + 0.5 * 10.0**-printed_decimals
    return [e is not None and abs(e - r) <= tol for e, r in zip(estimates, reference, strict=True)]


def run_scenario(activity: str, seed: int = 0, time_step_s: float = PAPER_TIME_STEP_S,
                 simulation: Simulation | None = None) -> ScenarioResult:
    """Simulate and identify one Table 3 scenario."""
    sc = table3_scenario(activity, seed, time_step_s)
    sim = simulation if simulation is not None else simulate(sc)
    rec = sim.recording(0)
    true = [float(f) for f in sim.truth["bridge_frequencies_hz"][:3]]
    dt = float(sim.solver_info["time_step_s"])
    # where the simulated data carries each mode (Newmark period elongation): the search guide
    guide = [float(f) for f in newmark_apparent_hz(true, dt)]
    walking = activity == "walking"
    speed = sc.pedestrians[0].resolved_speed_mps if walking else None  # type: ignore[union-attr]
    span = sc.bridge.length_m
    pm = paper_method(rec, guide, walking_speed_mps=speed, span_m=span if walking else None)
    hints: dict[str, Any] = {"speed_mps": speed, "span_m": span} if walking else {}
    est = pedsense_estimate(rec, guide, activity=activity, **hints)
    if walking:
        coupled = walking_coupled_reference_hz(sc)
    else:
        coupled = [float(f) for f in sim.truth["coupled_frequencies_hz"][:3]]
    return ScenarioResult(
        name=activity, seed=seed, true_hz=true, coupled_hz=coupled,
        paper_method_hz=pm, pedsense_hz=est.matched_hz, pedsense_all_hz=est.bridge_frequencies_hz,
        resolution_hz=rec.sample_rate_hz / rec.n_samples, n_samples=rec.n_samples,
    )


def _stats(values: np.ndarray) -> dict[str, Any]:
    v = values[np.isfinite(values)]
    if v.size == 0:
        return {"n": 0}
    return {"n": int(v.size), "median": float(np.median(v)), "mean": float(v.mean()),
            "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
            "min": float(v.min()), "max": float(v.max())}


def seed_rows(activity: str, seeds: range | list[int], time_step_s: float = PAPER_TIME_STEP_S,
              progress: Any = None) -> list[ScenarioResult]:
    """One :class:`ScenarioResult` per ambient seed."""
    rows = []
    for s in seeds:
        rows.append(run_scenario(activity, s, time_step_s))
        if progress is not None:
            progress()
    return rows


def seed_summary(activity: str, seeds: range | list[int], time_step_s: float = PAPER_TIME_STEP_S,
                 progress: Any = None, rows: list[ScenarioResult] | None = None) -> dict[str, Any]:
    """Statistics over ambient seeds of both estimators for one scenario."""
    if rows is None:
        rows = seed_rows(activity, seeds, time_step_s, progress)
    pm = np.array([[np.nan if v is None else v for v in r.paper_method_hz] for r in rows], float)
    ps = np.array([[np.nan if v is None else v for v in r.pedsense_hz] for r in rows], float)
    true = np.array(rows[0].true_hz)
    coupled = np.array(rows[0].coupled_hz)
    in_bin = np.array([within_one_bin(r.paper_method_hz, paper.TABLE3_HZ[activity], r.resolution_hz)
                       for r in rows])
    err_c = 100 * (ps[:, 0] - coupled[0]) / coupled[0]
    return {
        "name": activity,
        "seeds": [int(s) for s in seeds],
        "paper_method_hz": [_stats(pm[:, n]) for n in range(3)],
        "pedsense_hz": [_stats(ps[:, n]) for n in range(3)],
        "paper_method_within_one_bin_fraction": [float(x) for x in in_bin.mean(axis=0)],
        "pedsense_detected_fraction": [float(x) for x in np.isfinite(ps).mean(axis=0)],
        "pedsense_fb1_abs_error_vs_coupled_pct": _stats(np.abs(err_c)),
        "pedsense_fb1_within_0p3pct_of_coupled_fraction": float(np.mean(np.abs(err_c) <= 0.3)),
        "pedsense_abs_error_vs_true_pct": [_stats(np.abs(100 * (ps[:, n] - true[n]) / true[n]))
                                           for n in range(3)],
        "paper_method_abs_error_vs_true_pct": [_stats(np.abs(100 * (pm[:, n] - true[n]) / true[n]))
                                               for n in range(3)],
        "true_hz": true.tolist(),
        "coupled_hz": coupled.tolist(),
    }


def run_table3(seed: int = 0, n_seeds: int = 0, time_step_s: float = PAPER_TIME_STEP_S,
               progress: Any = None,
               rows_out: dict[str, list[ScenarioResult]] | None = None) -> dict[str, Any]:
    """Table 3 for ``seed``; with ``n_seeds`` > 0 also statistics over seeds ``seed … seed+n−1``.

    ``rows_out``, when given, receives the per-seed results (for plotting).
    """
    out: dict[str, Any] = {"scenarios": [], "time_step_s": time_step_s, "seed": seed}
    for act in ACTIVITIES:
        out["scenarios"].append(run_scenario(act, seed, time_step_s).to_dict())
        if progress is not None:
            progress()
    if n_seeds > 0:
        seeds = list(range(seed, seed + n_seeds))
        out["n_seeds"] = n_seeds
        out["over_seeds"] = []
        for act in ACTIVITIES:
            rows = seed_rows(act, seeds, time_step_s, progress)
            if rows_out is not None:
                rows_out[act] = rows
            out["over_seeds"].append(seed_summary(act, seeds, time_step_s, rows=rows))
    return out


def _bin_spread(scenario: dict[str, Any], rows: list[ScenarioResult]) -> str:
    """Where the paper method's bin of each mode outside one bin of the paper fell over seeds."""
    if not rows:
        return ""
    parts = []
    for n, ok in enumerate(scenario["within_one_bin_of_paper"]):
        if ok:
            continue
        bins = [round(x.paper_method_hz[n] / x.resolution_hz) for x in rows
                if x.paper_method_hz[n] is not None]
        paper_bin_ = round(paper.TABLE3_HZ[scenario["name"]][n] / rows[0].resolution_hz)
        counts = ", ".join(f"{b}: {bins.count(b)}" for b in sorted(set(bins)))
        parts.append(f"f_b{n + 1} over seeds {rows[0].seed}-{rows[-1].seed} lands in bin {counts} "
                     f"(the paper's is bin {paper_bin_}; seed {scenario['seed']}: bin "
                     f"{round(scenario['paper_method_hz'][n] / rows[0].resolution_hz)})")
    return ("; " + "; ".join(parts)) if parts else ""


def _target_why(activity: str, rows: list[ScenarioResult]) -> str:
    """Why pedsense's f_b1 misses 0.3 % on some seeds, in numbers of these seeds."""
    if not rows:
        return ""
    from math import erf, pi, sqrt

    from pedsense.model import standing_sdof
    from pedsense.model.coupled_modes import coupled_modes

    c = rows[0].coupled_hz[0]
    err = np.array([np.nan if x.pedsense_hz[0] is None else 100 * (x.pedsense_hz[0] - c) / c
                    for x in rows])
    err = err[np.isfinite(err)]
    if err.size == 0:
        return ""
    worst = rows[int(np.nanargmax(np.abs([np.nan if x.pedsense_hz[0] is None
                                          else x.pedsense_hz[0] - c for x in rows])))].seed
    if activity == "walking":
        return (f"the errors lean low (mean {err.mean():+.2f} %, {int((err < 0).sum())} of "
                f"{err.size} below), so part of it is the reference: a walker has no single "
                "coupled frequency, and the crossing mean weighted by φ1(x)² is an assumption of "
                f"what the record holds; the spread (σ = {err.std(ddof=1):.2f} %) is as large")
    sc = table3_scenario(activity, rows[0].seed)
    bridge = sc.bridge.build()
    xi = float(coupled_modes(bridge, [(standing_sdof(sc.pedestrians[0].mass_kg),
                                       sc.pedestrians[0].position_m)], 1).damping_ratios[0])
    floor = 100 * sqrt(xi / (2 * pi * c * paper.DURATION_S))
    share = erf(0.3 / (floor * sqrt(2)))
    return (f"mode 1 is damped only by the body (ξ = {100 * xi:.2f} %); the output-only variance "
            f"floor sqrt(ξ / (2π f T)) of one 22 s record is σ = {floor:.2f} %, which leaves "
            f"{share:.0%} of seeds within 0.3 % at best, so 95 % is out of reach for one record"
            + (f"; the worst seed ({worst}, {np.abs(err).max():.2f} %) is "
               f"{np.abs(err).max() / floor:.0f} σ out, more than that scatter"
               if np.abs(err).max() > 3 * floor else ""))


def table3_study(out, seed: int = 0, progress: Any = None, n_seeds: int = 20):
    """Table 3 as a study: files, findings and the issue's targets checked on computed data."""
    from pathlib import Path

    from pedsense.studies import plotting as P
    from pedsense.studies.common import StudyResult, write_columns, write_json

    out = Path(out)
    per: dict[str, list[ScenarioResult]] = {}
    data = run_table3(seed, n_seeds, progress=progress, rows_out=per)
    default_step = run_table3(seed, 0, time_step_s=5e-4)
    data["at_pedsense_default_step"] = {"time_step_s": 5e-4, "scenarios": default_step["scenarios"]}
    r = StudyResult("table3", "Table 3: identified footbridge frequencies", paper.STATEMENTS["table3"])
    r.findings = data
    for s in data["scenarios"]:
        r.check(f"{s['name']}, seed {seed}: paper method within one FFT bin of each paper value",
                all(s["within_one_bin_of_paper"]),
                ", ".join(f"{v:.3f}" if v is not None else "—" for v in s["paper_method_hz"])
                + f" vs {', '.join(f'{v:.3f}' for v in s['paper_hz'])} Hz",
                why="the ambient force's realisation moves the highest bin of a random response "
                    "by a bin or two; the paper's seed is unknown (the medians over seeds are "
                    "the check below)" + _bin_spread(s, per.get(s["name"], [])))
    for s in data.get("over_seeds", []):
        med = [x.get("median") for x in s["paper_method_hz"]]
        ok = within_one_bin(med, paper.TABLE3_HZ[s["name"]], 1.0 / (WALKING_DURATION_S if s["name"] == "walking" else paper.DURATION_S))
        r.check(f"{s['name']}, {len(s['seeds'])} seeds: median paper-method value within one bin of "
                "each paper value", all(ok),
                ", ".join(f"{v:.3f}" for v in med) + " Hz; per-seed within-one-bin rate "
                + ", ".join(f"{x:.0%}" for x in s["paper_method_within_one_bin_fraction"]))
        e = s["pedsense_fb1_abs_error_vs_coupled_pct"]
        r.check(f"{s['name']}, {len(s['seeds'])} seeds: pedsense f_b1 within 0.3 % of the coupled "
                "frequency on >= 95 % of seeds (pedsense's own accuracy target, not a statement of "
                "the paper, whose Table 3 errors are 0.1-1.4 %)",
                s["pedsense_fb1_within_0p3pct_of_coupled_fraction"] >= 0.95,
                f"{s['pedsense_fb1_within_0p3pct_of_coupled_fraction']:.0%} of seeds; median abs. error "
                f"{e.get('median', float('nan')):.3f} %, max {e.get('max', float('nan')):.3f} % "
                f"(vs {s['coupled_hz'][0]:.4f} Hz)",
                why=_target_why(s["name"], per.get(s["name"], [])))
    rows = []
    for s in data["scenarios"]:
        for n in range(3):
            rows.append({"scenario": s["name"], "mode": n + 1, "paper_hz": s["paper_hz"][n],
                         "paper_method_hz": s["paper_method_hz"][n], "pedsense_hz": s["pedsense_hz"][n],
                         "true_hz": s["true_hz"][n], "coupled_hz": s["coupled_hz"][n]})
    r.files.append(write_columns(out / "table3.csv", {k: [row[k] for row in rows] for k in rows[0]}))
    seeds = list(range(seed, seed + max(n_seeds, 1)))
    if not per:  # no seed statistics requested: plot the single realisation
        per = {act: [run_scenario(act, seed)] for act in ACTIVITIES}
    fig, ax = P.figure(3, 3, height_per_row=2.4)
    for i, act in enumerate(ACTIVITIES):
        for n in range(3):
            a = ax[i, n]
            pm = [x.paper_method_hz[n] for x in per[act]]
            ps = [x.pedsense_hz[n] for x in per[act]]
            a.plot(seeds, [np.nan if v is None else v for v in pm], "s", ms=4, label="paper method")
            a.plot(seeds, [np.nan if v is None else v for v in ps], "o", ms=3, label="pedsense")
            a.axhline(paper.TABLE3_HZ[act][n], color="k", ls="--", lw=0.8, label="paper Table 3")
            a.axhline(per[act][0].true_hz[n], color="tab:red", lw=0.8, label="true (FE)")
            a.axhline(per[act][0].coupled_hz[n], color="tab:purple", ls=":", lw=0.8,
                      label="coupled")
            a.set_xlabel("ambient seed")
            a.set_ylabel(f"f_b{n + 1} (Hz)")
            a.set_title(f"{act}, f_b{n + 1}", fontsize=9)
            a.grid(alpha=0.3)
    ax[0, 0].legend(fontsize=6)
    r.files.append(P.save(fig, out / "table3.png"))
    r.files.append(write_json(out / "table3.json", r.to_dict()))
    return r
