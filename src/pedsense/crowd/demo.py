"""Damage/ageing demonstration: does the crowd notice a 10 % loss of EI over one element?

Two bridges share a baseline period (the paper's 33 m footbridge, 10 elements,
1 % damping): crowds of random pedestrians cross the healthy bridge for
``baseline_windows`` weekly windows. Afterwards one bridge stays healthy (the
control) while the other loses ``loss_fraction`` of EI over element
``element`` (0-based; element 4 of 10 ends at midspan), and ``after_windows``
more windows of crowds cross each. :func:`pedsense.crowd.tracking.track` then
runs on both histories with the same settings. The FE frequency shift of the
damage (``Footbridge.with_stiffness_loss``) is reported next to what the crowd
measured. Each crossing is simulated and identified blind, exactly as in
:mod:`pedsense.crowd.validate`.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from datetime import UTC, datetime, timedelta
from typing import Any

import numpy as np

from pedsense.crowd.aggregate import CrowdPeaks, crowd_identify_options, peak_records
from pedsense.crowd.tracking import track
from pedsense.crowd.validate import crowd_scenarios
from pedsense.model import bridge as model_bridge

#: The paper's footbridge (§3.1) with 1 % Rayleigh damping.
PAPER_BRIDGE: dict[str, Any] = {**model_bridge.PAPER_BRIDGE, "damping_ratio": 0.01}
T0 = datetime(2026, 1, 5, tzinfo=UTC)  # a Monday


def _crossing_peaks(job: tuple[dict[str, Any], dict[str, Any]]) -> list[tuple[float, float, float, float, str]]:
    """Simulate one crossing and return its stored-peak rows (top-level: picklable)."""
    from pedsense.signal import identify
    from pedsense.simulate import Scenario, simulate

    scenario, identify_options = job
    rec = simulate(Scenario.from_dict(scenario)).recording(0)
    return peak_records(identify(rec, use_metadata=False, **identify_options), 16)


def _bridge(factors: list[float] | None) -> dict[str, Any]:
    b = dict(PAPER_BRIDGE)
    if factors is not None:
        b["element_stiffness_factors"] = factors
    return b


def damage_demonstration(
    *,
    crossings_per_window: int = 20,
    baseline_windows: int = 3,
    after_windows: int = 1,
    element: int = 4,
    loss_fraction: float = 0.10,
    k_sigma: float = 3.0,
    threshold_pct: float = 0.5,
    seed: int = 0,
    workers: int | None = None,
    identify_options: dict[str, Any] | None = None,
    duration_s: float = 22.0,
) -> dict[str, Any]:
    """Run the demonstration; return FE shifts, the crowd's measurements and both sets of flags.

    ``duration_s`` caps every record (walkers still on the span are cut there).
    """
    from pedsense.model import Footbridge

    n_el = int(PAPER_BRIDGE["elements"])
    healthy = Footbridge(PAPER_BRIDGE["length_m"], PAPER_BRIDGE["flexural_rigidity_Nm2"],
                         PAPER_BRIDGE["mass_per_length_kgm"], n_el, PAPER_BRIDGE["damping_ratio"])
    damaged = healthy.with_stiffness_loss(element, loss_fraction)
    f_h = [float(f) for f in healthy.frequencies_hz[:3]]
    f_d = [float(f) for f in damaged.frequencies_hz[:3]]
    factors = [1.0] * n_el
    factors[element] = 1.0 - loss_fraction

    rng = np.random.default_rng([seed, 7])
    n_base = baseline_windows * crossings_per_window
    n_after = after_windows * crossings_per_window
    base = crowd_scenarios(_bridge(None), n_base, rng)
    control = crowd_scenarios(_bridge(None), n_after, rng)
    damage = crowd_scenarios(_bridge(factors), n_after, rng)
    for d in base + control + damage:
        d["simulation"]["duration_s"] = float(duration_s)
    opts = crowd_identify_options(identify_options)
    jobs = [(d, opts) for d in base + control + damage]
    if workers == 1:
        rows = [_crossing_peaks(j) for j in jobs]
    else:
        with ProcessPoolExecutor(max_workers=workers) as ex:
            rows = list(ex.map(_crossing_peaks, jobs, chunksize=4))

    week = timedelta(days=7)
    per_window = crossings_per_window

    def starts(n: int, first_window: int) -> list[datetime]:
        # spread each window's crossings over the week
        return [T0 + (first_window + k // per_window) * week
                + (k % per_window) * week / per_window for k in range(n)]

    t_base = starts(n_base, 0)
    t_after = starts(n_after, baseline_windows)

    def frame(rows_: list[list[tuple]], times: list[datetime]) -> CrowdPeaks:
        rid, f, snr, unc, lab, st = [], [], [], [], [], []
        for i, (rr, t) in enumerate(zip(rows_, times, strict=True)):
            for fr, _a, s, u, la in rr:
                rid.append(i)
                f.append(fr)
                snr.append(s)
                unc.append(u)
                lab.append(la)
                st.append(np.datetime64(t.replace(tzinfo=None), "us"))
        return CrowdPeaks(np.array(rid, dtype=np.int64), np.array(f), np.array(snr),
                          np.array(unc), np.array(lab, dtype=np.str_), np.arange(len(rows_)),
                          np.array(st, dtype="datetime64[us]"))

    rows_base = rows[:n_base]
    rows_control = rows[n_base:n_base + n_after]
    rows_damage = rows[n_base + n_after:]
    settings = {"scheme": "week", "baseline": baseline_windows, "k_sigma": k_sigma,
                "threshold_pct": threshold_pct}
    tr_control = track(frame(rows_base + rows_control, t_base + t_after), **settings)
    tr_damage = track(frame(rows_base + rows_damage, t_base + t_after), **settings)

    def summary(tr: Any) -> dict[str, Any]:
        return {
            "baseline_modes_hz": [m.frequency_hz for m in tr.baseline.modes],
            "windows": [w.to_dict() for w in tr.windows],
            "flags": [f.to_dict() for f in tr.flags],
        }

    def first_flag(tr: Any, mode_hz: float) -> dict[str, Any] | None:
        for fl in tr.flags:
            if abs(fl.baseline_hz / mode_hz - 1.0) < 0.03:
                return fl.to_dict()
        return None

    ctrl, dmg = summary(tr_control), summary(tr_damage)
    f1_flag = first_flag(tr_damage, f_h[0])
    after_f1 = [c["shift_pct"] for w in dmg["windows"] if not w["in_baseline"]
                for c in w["comparisons"] if abs(c["baseline_hz"] / f_h[0] - 1) < 0.03
                and c["shift_pct"] is not None]
    return {
        "bridge": dict(PAPER_BRIDGE), "element": element, "loss_fraction": loss_fraction,
        "fe_healthy_hz": f_h, "fe_damaged_hz": f_d,
        "fe_shift_pct": [100.0 * (d / h - 1.0) for h, d in zip(f_h, f_d, strict=True)],
        "crossings_per_window": crossings_per_window, "baseline_windows": baseline_windows,
        "after_windows": after_windows, "crossings_after_change": n_after,
        "k_sigma": k_sigma, "threshold_pct": threshold_pct, "seed": seed,
        "control": ctrl, "damaged": dmg,
        "control_flags": len(ctrl["flags"]), "damaged_flags": len(dmg["flags"]),
        "f1_flag": f1_flag, "measured_f1_shift_pct": after_f1,
    }
