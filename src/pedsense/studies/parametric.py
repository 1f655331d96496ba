"""Parametric studies of §4: pedestrian mass (Fig. 14), walking speed (Fig. 15),
measurement noise (Figs. 16-17), bridge stiffness (Fig. 18) and damping (Fig. 19).

Each varies one parameter of the §3 scenarios with the same ambient seed, so
differences come from the parameter, not from a new random realisation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pedsense.model import GAITS
from pedsense.simulate import Simulation, simulate
from pedsense.studies import paper
from pedsense.studies.common import (
    Progress,
    StudyResult,
    hump_pair,
    isolated_mode_snr_db,
    peak_amplitude,
    peak_snr_db,
    spectra_of,
    write_columns,
    write_json,
    write_spectra,
)
from pedsense.studies.methods import blind_identify, match, paper_bin
from pedsense.studies.scenarios import paper_scenario
from pedsense.studies.walking import hann_spectrum_padded

MASSES_KG: tuple[float, ...] = (40.0, 60.0, 80.0, 100.0)
NOISE_LEVELS: tuple[float, ...] = (0.0, 0.02, 0.05, 0.10, 0.20)
DAMPING_RATIOS: tuple[float, ...] = (0.0, 0.01, 0.02, 0.05)
GAIT_ORDER: tuple[str, ...] = ("slow", "normal", "fast", "jog")
#: a matched blind identification must lie within this fraction of the true mode
DETECT_FRACTION = 0.01


def _tick(progress: Progress) -> None:
    if progress:
        progress()


def _modes(sim: Simulation) -> list[float]:
    """Frequencies a phone sees: coupled for a fixed pedestrian, empty bridge for a walker."""
    c = sim.truth.get("coupled_frequencies_hz")
    return list(c) if c else list(sim.truth["bridge_frequencies_hz"][:3])


def _identify(sim: Simulation) -> Any:
    """pedsense's identify() on pedestrian 0's record (activity hint, plus speed/span for
    walkers)."""
    p = sim.scenario.pedestrians[0]
    hints: dict[str, Any] = {"activity": p.activity}
    if p.activity == "walking":
        hints.update(speed_mps=p.resolved_speed_mps, span_m=sim.scenario.bridge.length_m)  # type: ignore[union-attr]
    return blind_identify(sim.recording(0), **hints)


def _blind(sim: Simulation, modes: list[float]) -> tuple[list[float | None], float | None]:
    """:func:`_identify`'s bridge frequencies matched to ``modes``, and its pacing rate."""
    idn = _identify(sim)
    return match(idn.bridge_frequencies_hz, modes, DETECT_FRACTION), idn.pacing_hz


def _label_near(idn: Any, f_hz: float) -> str | None:
    """What identification called its peak nearest ``f_hz`` (within :data:`DETECT_FRACTION`):
    ``"pacing k=4"``, ``"hump"``, ``"unknown"``, ...; None without a peak there."""
    near = [p for p in idn.peaks if abs(p.frequency_hz - f_hz) <= DETECT_FRACTION * f_hz]
    if not near:
        return None
    p = min(near, key=lambda q: abs(q.frequency_hz - f_hz))
    return f"{p.label} k={p.harmonic}" if p.label == "pacing" and p.harmonic else p.label


def missed_modes_text(modes: list[float], blind: list[float | None], labels: list[str | None],
                      pacing_hz: float | None, first: int = 0) -> str:
    """What blind identification made of each mode from ``first`` on that it did not report:
    the label of its peak there and the mode's ratio to the pacing rate."""
    parts = []
    for n in range(first, len(modes)):
        if blind[n] is not None:
            continue
        f = modes[n]
        ratio = f" = {f / pacing_hz:.2f} f_p" if pacing_hz else ""
        what = ("no peak reported there" if labels[n] is None else
                f"its peak labelled {labels[n]}")
        parts.append(f"f_b{n + 1} = {f:.2f} Hz{ratio}: {what}")
    return ("; blind misses " + "; ".join(parts)) if parts else ""


#: a bridge peak is "visible" (identifiable knowing where to look, as in the paper's plots)
#: when it stands this far above the local median floor
VISIBLE_SNR_DB = 10.0


def _damping(sim: Simulation) -> list[float]:
    """Damping ratios of :func:`_modes` (coupled for a fixed pedestrian, the bridge's for a walker)."""
    c = sim.truth.get("coupled_damping_ratios")
    return list(c) if c else list(sim.truth["modal_damping_ratios"][:3])


def _snr(spec, modes: list[float], zetas: list[float]) -> list[float]:
    """Each mode's level over the spectrum around it (dB), the floor taken outside a damped
    mode's own half-power band (:func:`~pedsense.studies.common.peak_snr_db`)."""
    return [peak_snr_db(spec, f, damping_ratio=z) for f, z in zip(modes, zetas, strict=True)]


def _visible(spec, modes: list[float], zetas: list[float]) -> list[bool]:
    return [bool(v >= VISIBLE_SNR_DB) for v in _snr(spec, modes, zetas)]


def _monotone(values: list[float], increasing: bool) -> bool:
    d = np.diff(np.asarray(values, float))
    return bool(np.all(d > 0) if increasing else np.all(d < 0))


def _fmt(values: list[float]) -> str:
    return ", ".join(f"{v:.3g}" for v in values)


def _spread_pct(values: list[float]) -> float:
    """(max - min) / min of ``values``, in percent."""
    return 100.0 * (max(values) - min(values)) / min(values)


def _fmt_hz(values: list[float | None]) -> str:
    """Identified frequencies to 0.1 mHz, ``none`` where a mode was not found."""
    return "[" + ", ".join("none" if v is None else f"{v:.4f}" for v in values) + "] Hz"


# ------------------------------------------------------------------ Fig. 14: mass
def _mass_trend_panel(ax, amps: dict[str, list[float]], walking: bool, label: str) -> None:
    """The spectral amplitude at f_b1..f_b3 (and, for the walker, the 2 Hz pacing line) per
    mass, over its value at the lightest mass: the trend the checks test, which the spectra
    (on top of each other on a log scale) do not show."""
    names = ["f_b1", "f_b2", "f_b3"] + (["2 Hz (f_p)"] if walking else [])
    first = amps[f"{MASSES_KG[0]:g}"]
    for n, name in enumerate(names):
        rel = [amps[f"{m:g}"][n] / first[n] if first[n] > 0 else np.nan for m in MASSES_KG]
        ax.plot(MASSES_KG, rel, "o-", ms=4, lw=1.0, label=name)
    ax.axhline(1.0, color="0.6", lw=0.6)
    ax.set_xlabel("Pedestrian mass (kg)")
    ax.set_ylabel(f"Amplitude / at {MASSES_KG[0]:g} kg")
    ax.set_title(f"peak amplitudes vs mass, {label}", fontsize=9)
    ax.set_xticks(list(MASSES_KG))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def fig14(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 14: masses 40/60/80/100 kg; standing & jumping at 9.9 m, standing at 13.2 m, walking."""
    from pedsense.studies import plotting as P

    cases = [("standing", 9.9, "standing at x = 9.9 m"), ("jumping", 9.9, "jumping at x = 9.9 m"),
             ("standing", 13.2, "standing at x = 13.2 m"), ("walking", None, "walking")]
    r = StudyResult("fig14", "Influence of pedestrian mass", paper.STATEMENTS["fig14"])
    fig, ax = P.figure(4, 3, width=15.0, height_per_row=2.6)
    amps: dict[str, dict[str, list[float]]] = {}
    peaks: dict[str, list[float]] = {}
    detected: dict[str, dict[str, list[float | None]]] = {}
    visible: dict[str, dict[str, list[bool]]] = {}
    transfer: dict[str, dict[str, list[float]]] = {}
    zeta: dict[str, dict[str, list[float]]] = {}
    spectra = {}
    for i, (act, x, label) in enumerate(cases):
        key = f"{act}_{x:g}m" if x is not None else act
        amps[key], transfer[key], zeta[key] = {}, {}, {}
        peaks[key] = []
        detected[key] = {}
        visible[key] = {}
        tseries, sseries = [], []
        for m in MASSES_KG:
            kw: dict[str, Any] = {"mass_kg": m}
            if x is not None:
                kw["position_m"] = x
            sim = simulate(paper_scenario(act, seed=seed, **kw))  # type: ignore[arg-type]
            ped, br = spectra_of(sim, station=None if act == "walking" else 0)
            modes = _modes(sim)
            probe = modes + ([2.0, 4.0, 6.0] if act == "walking" else [])
            amps[key][f"{m:g}"] = [peak_amplitude(ped, f) for f in probe]
            if br is not None:  # the station is at the pedestrian: the body's transmissibility
                transfer[key][f"{m:g}"] = [peak_amplitude(ped, f) / peak_amplitude(br, f) for f in modes]
                zeta[key][f"{m:g}"] = _damping(sim)
            peaks[key].append(float(np.abs(sim.pedestrian_acceleration_mps2[0]).max()))
            detected[key][f"{m:g}"] = _blind(sim, modes)[0]
            visible[key][f"{m:g}"] = _visible(ped, modes, _damping(sim))
            tseries.append((f"{m:g} kg", sim.pedestrian_acceleration_mps2[0]))
            sseries.append((f"{m:g} kg", ped))
            spectra[f"{key}_{m:g}kg"] = ped
            _tick(progress)
        P.time_panel(ax[i, 0], sim.time_s, tseries, title=f"accelerations, {label}")
        P.spectrum_panel(ax[i, 1], sseries, modes=sim.truth["bridge_frequencies_hz"][:3], log=True,
                         pacing=[2, 4, 6] if act == "walking" else (), title=f"spectra, {label}")
        _mass_trend_panel(ax[i, 2], amps[key], act == "walking", label)
    r.files.append(P.save(fig, out / "fig14.png"))

    def trend(key: str, n: int) -> list[float]:
        return [amps[key][f"{m:g}"][n] for m in MASSES_KG]

    r.findings = {"masses_kg": list(MASSES_KG), "amplitudes_mps2": amps,
                  "peak_abs_acceleration_mps2": peaks, "blind_identified_hz": detected,
                  "visible": visible, "pedestrian_over_bridge_ratio": transfer,
                  "coupled_damping_ratios": zeta}
    for key in ("standing_9.9m", "jumping_9.9m"):
        r.check(f"{key}: amplitude at f_b1 increases with mass", _monotone(trend(key, 0), True),
                _fmt(trend(key, 0)))
        t3 = [transfer[key][f"{m:g}"][2] for m in MASSES_KG]
        z3 = [100 * zeta[key][f"{m:g}"][2] for m in MASSES_KG]
        r.check(f"{key}: amplitude at f_b3 increases with mass", _monotone(trend(key, 2), True),
                _fmt(trend(key, 2)),
                why="not what the paper's model gives: Eq. (1) scales every body parameter with "
                    "M_p, so the body passes f_b3 alike at every mass (pedestrian/bridge "
                    f"{_fmt(t3)}, within {_spread_pct(t3):.1f} %), while the damping it adds to "
                    f"mode 3 {'grows' if _monotone(z3, True) else 'changes'} with mass "
                    f"(ξ3 = {_fmt(z3)} %), so the bridge's f_b3, and the body's with it, "
                    f"{'falls' if _monotone(trend(key, 2), False) else 'does not rise steadily'}"
                    " (docs/reproduction.md: the same on ambient seeds 0, 1, 2)")
        r.check(f"{key}: amplitude at f_b2 decreases with mass", _monotone(trend(key, 1), False),
                _fmt(trend(key, 1)))
    r.check("standing/jumping at 9.9 m: vibration amplitude (peak |a|) increases with mass",
            _monotone(peaks["standing_9.9m"], True) and _monotone(peaks["jumping_9.9m"], True),
            f"standing {_fmt(peaks['standing_9.9m'])}; jumping {_fmt(peaks['jumping_9.9m'])}",
            why="the standing case is ambient-only: by Eq. (7) the standing body puts no load on "
                "the bridge (F_c = F_p'), so a heavier one adds mass and damping, not force: the "
                f"standing peak stays within {_spread_pct(peaks['standing_9.9m']):.0f} % over "
                "40-100 kg (the jumping peak, where the body is the load, grows with mass)")
    r.check("walking: heavier pedestrians give larger amplitudes at the pacing lines and f_b1",
            all(_monotone(trend("walking", n), True) for n in (0, 3, 4, 5)),
            f"f_b1 {_fmt(trend('walking', 0))}; 2 Hz {_fmt(trend('walking', 3))}")
    seen = [v[0] for d in visible.values() for v in d.values()]
    found = [v[0] is not None for d in detected.values() for v in d.values()]
    r.check("mass has a minor influence on identification: f_b1 visible (>= 10 dB) for every mass "
            "and case", all(seen), f"visible {sum(seen)}/{len(seen)}; identified blind "
            f"{sum(found)}/{len(found)}")
    r.files.append(write_spectra(out / "fig14_spectra.csv", spectra, fmax_hz=40.0))
    r.files.append(write_json(out / "fig14.json", r.to_dict()))
    return r


# ------------------------------------------------------------------ Fig. 15: gait
def accuracy_with_speed(gaits: list[dict[str, Any]]) -> tuple[bool, str, str]:
    """The check of "a higher walking speed reduces frequency resolution, thereby lowering
    identification accuracy" (§4.2, conclusion v): (verdict, measured, why).

    ``gaits``, slowest first, each with ``paper_method_fb1_hz`` (None: no peak found),
    ``true_fb1_hz`` and ``resolution_hz`` (1/T of its record). The resolution itself is the
    record's length, set by the crossing time T = L/v, so it cannot be a result; what the
    record decides is the error, which must be larger at the fastest gait than at the slowest.
    """
    res_hz = [g["resolution_hz"] for g in gaits]
    true = [g["true_fb1_hz"] for g in gaits]
    est = [g["paper_method_fb1_hz"] for g in gaits]
    err = [None if e is None else e - t for e, t in zip(est, true, strict=True)]
    passed = err[0] is not None and err[-1] is not None and abs(err[-1]) > abs(err[0])
    measured = (f"Δf = {_fmt(res_hz)} Hz (1/T with T = L/v, the crossing time: set by the "
                "speed, not a result); paper-method f_b1 − true = "
                + ", ".join("no peak" if e is None else f"{e:+.4f}" for e in err) + " Hz")
    # the error of an FFT bin: where the true frequency falls on the record's grid k/T, plus
    # whole bins where the random response tops a bin beside the nearest one
    grid = [round(t / d) * d - t for t, d in zip(true, res_hz, strict=True)]
    off = [None if e is None else round((e - q) / d) for e, q, d in zip(err, grid, res_hz, strict=True)]
    why = (f"an FFT bin's error is where the true f_b1 ({true[0]:.4f} Hz) falls on each record's "
           f"grid k/T, whose nearest bin lies {_fmt([abs(q) for q in grid])} Hz from it, plus a "
           "whole bin where the random response tops the bin beside it ("
           + ", ".join("—" if k is None else f"{k:+d}" if k else "0" for k in off) + " bins); what grows "
           f"with speed is the bound Δf/2 ({_fmt([d / 2 for d in res_hz])} Hz), not the error "
           "of a given frequency")
    return passed, measured, why


def fig15(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 15: the four gaits of Table 2, one crossing each."""
    from pedsense.studies import plotting as P

    r = StudyResult("fig15", "Influence of walking speed (Table 2 gaits)", paper.STATEMENTS["fig15"])
    fig, ax = P.figure(4, 2, height_per_row=2.6)
    res: dict[str, Any] = {}
    spectra = {}
    for i, g in enumerate(GAIT_ORDER):
        gait = GAITS[g]
        # one crossing, sampled t = 0 ... T inclusive (as the paper's 3.4965 Hz = 35/10.01 s shows)
        duration = round(paper.BRIDGE["length_m"] / gait.speed_mps + 0.01, 2)
        sim = simulate(paper_scenario("walking", seed=seed, gait=g, duration_s=duration))
        ped, _ = spectra_of(sim, station=None)
        true = sim.truth["bridge_frequencies_hz"][:3]
        fine = hann_spectrum_padded(sim.pedestrian_acceleration_mps2[0], sim.sample_rate_hz)
        h2 = hump_pair(fine, true[1], 2 * gait.speed_mps / (2 * paper.BRIDGE["length_m"]))
        blind, fp = _blind(sim, true)
        strongest_3_4 = paper_bin(ped, 3.5, 0.15)  # strongest peak in 2.98-4.03 Hz
        res[g] = {
            "pacing_hz": gait.pacing_hz, "speed_mps": gait.speed_mps, "duration_s": duration,
            "resolution_hz": ped.resolution_hz,
            "paper_method_fb1_hz": paper_bin(ped, true[0]), "true_fb1_hz": true[0],
            "strongest_peak_3_to_4hz": strongest_3_4,
            "amplitude_2nd_harmonic_mps2": peak_amplitude(ped, 2 * gait.pacing_hz),
            "amplitude_fb1_mps2": peak_amplitude(ped, true[0]),
            "hump_mode2": h2, "blind_identified_hz": blind, "blind_pacing_hz": fp,
        }
        spectra[g] = ped
        P.time_panel(ax[i, 0], sim.time_s, [("pedestrian", sim.pedestrian_acceleration_mps2[0])],
                     title=f"({'aceg'[i]}) accelerations, v = {gait.speed_mps} m/s")
        P.spectrum_panel(ax[i, 1], [("pedestrian", ped)], modes=true, log=True,
                         pacing=[gait.pacing_hz * k for k in (1, 2, 3)],
                         title=f"({'bdfh'[i]}) spectrum, v = {gait.speed_mps} m/s, "
                               f"f_p = {gait.pacing_hz} Hz")
        _tick(progress)
    r.files.append(P.save(fig, out / "fig15.png"))
    r.findings = res
    slow = res["slow"]
    s34 = slow["strongest_peak_3_to_4hz"]
    r.check("slow walk (1.1 m/s): the 2nd harmonic 3.4 Hz is the strongest peak near f_b1 (masks it)",
            s34 is not None and abs(s34 - 3.4) <= slow["resolution_hz"],
            ("no peak in 3-4 Hz" if s34 is None else f"strongest peak in 3-4 Hz at {s34:.3f} Hz")
            + f"; blind f_b1: {_fmt_hz(slow['blind_identified_hz'][:1])}")
    jog = res["jog"]
    r.check("jogging (3.3 m/s): f_b1 identified (paper method) within one bin of the paper's 3.4965 Hz",
            jog["paper_method_fb1_hz"] is not None
            and abs(jog["paper_method_fb1_hz"] - paper.JOG_IDENTIFIED_FB1_HZ) <= jog["resolution_hz"] + 5e-4,
            _jog_measured(jog))
    splits = [res[g]["hump_mode2"]["half_split_hz"] if res[g]["hump_mode2"] else float("nan")
              for g in GAIT_ORDER]
    r.check("the camel hump widens with speed (mode-2 half split increases)",
            bool(np.all(np.diff(splits) > 0)),
            "half splits " + _fmt(splits) + " Hz vs theory " + _fmt(
                [2 * GAITS[g].speed_mps / 66 for g in GAIT_ORDER]))
    ok, measured, why = accuracy_with_speed([res[g] for g in GAIT_ORDER])
    r.check("faster crossings coarsen the resolution 1/T and so lower the identification "
            "accuracy: the paper method's f_b1 error at 3.3 m/s exceeds the one at 1.1 m/s",
            ok, measured, why=why)
    r.files.append(write_spectra(out / "fig15_spectra.csv", spectra))
    r.files.append(write_json(out / "fig15.json", r.to_dict()))
    return r


def _jog_measured(jog: dict[str, Any]) -> str:
    """Where the jog's paper-method f_b1 lies, in bins, from the true f_b1 and from the paper's."""
    pm, d, true = jog["paper_method_fb1_hz"], jog["resolution_hz"], jog["true_fb1_hz"]
    if pm is None:
        return f"no peak within ±5 % of the true {true:.4f} Hz (Δf = {d:.4f} Hz)"
    from_true = round((pm - true) / d)
    from_paper = round((pm - paper.JOG_IDENTIFIED_FB1_HZ) / d)
    where = ("the bin nearest" if from_true == 0 else
             f"{abs(from_true)} bin(s) {'above' if from_true > 0 else 'below'}")
    out = f"{pm:.4f} Hz (Δf = {d:.4f} Hz), {where} the true {true:.4f} Hz; "
    if from_paper == 0:
        return out + "the paper's bin"
    out += (f"the paper's 3.4965 Hz (0.1 Hz low) lies {abs(from_paper)} bin(s) "
            f"{'below' if from_paper > 0 else 'above'} it")
    if from_true == 0 and from_paper == 1:
        out += (": the check holds by its one-bin tolerance, not by reading f_b1 a bin low as "
                "the paper did")
    return out


# ------------------------------------------------------------------ Figs. 16-17: noise
#: Eq. (10)'s noise has the standard deviation E_c σ_s; n samples estimate a standard deviation
#: to 1/sqrt(2(n − 1)) (1.5 % for a 22 s record at 100 Hz), so 5 % is over three of those
EQ10_TOLERANCE = 0.05


def eq10_noise_ratios(series: dict[str, dict[float, tuple[np.ndarray, np.ndarray]]],
                      ) -> dict[str, dict[str, float]]:
    """std(s_c − s) / (E_c σ_s) per record and noise level E_c > 0: 1 for Eq. (10)'s noise.

    ``series``: name -> {E_c: (contaminated s_c, noise-free s)}.
    """
    return {name: {f"{lv:g}": float(np.std(np.asarray(sc, float) - np.asarray(s, float))
                                    / (lv * np.std(np.asarray(s, float))))
                   for lv, (sc, s) in levels.items() if lv > 0}
            for name, levels in series.items()}


def eq10_check(ratios: dict[str, dict[str, float]], tolerance: float = EQ10_TOLERANCE) -> bool:
    """Every ratio of :func:`eq10_noise_ratios` within ``tolerance`` of 1."""
    vals = [v for d in ratios.values() for v in d.values()]
    return bool(vals) and all(np.isfinite(v) and abs(v - 1.0) <= tolerance for v in vals)


def _noise_runs(seed: int, progress: Progress) -> dict[str, dict[float, Simulation]]:
    runs: dict[str, dict[float, Simulation]] = {}
    for act in ("standing", "jumping", "walking"):
        runs[act] = {}
        for lv in NOISE_LEVELS:
            runs[act][lv] = simulate(paper_scenario(act, seed=seed, noise_level=lv))  # type: ignore[arg-type]
            _tick(progress)
    return runs


def fig16(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 16: pedestrian response 0-5 s without noise and with 2 % and 20 % noise (Eq. 10)."""
    from pedsense.studies import plotting as P

    r = StudyResult("fig16", "Pedestrian response with measurement noise", paper.STATEMENTS["fig16"])
    fig, ax = P.figure(3, 1, width=10)
    corr: dict[str, dict[str, float]] = {}
    cols: dict[str, np.ndarray] = {}
    pairs: dict[str, dict[float, tuple[np.ndarray, np.ndarray]]] = {}
    for i, act in enumerate(("standing", "jumping", "walking")):
        corr[act], pairs[act] = {}, {}
        series = []
        for lv in (0.0, 0.02, 0.20):
            sim = simulate(paper_scenario(act, seed=seed, noise_level=lv))  # type: ignore[arg-type]
            a = sim.pedestrian_acceleration_mps2[0]
            c = sim.pedestrian_acceleration_clean_mps2[0]
            corr[act][f"{lv:g}"] = float(np.corrcoef(a, c)[0, 1])
            pairs[act][lv] = (a, c)
            series.append((f"{lv * 100:g} % noise", a))
            cols[f"{act}_{lv * 100:g}pct"] = a
            _tick(progress)
        P.time_panel(ax[i, 0], sim.time_s, series, tmax=5.0, title=f"({'abc'[i]}) {act}")
    r.files.append(P.save(fig, out / "fig16.png"))
    ratios = eq10_noise_ratios(pairs)
    r.findings = {"correlation_with_clean": corr, "noise_std_over_level_times_signal_std": ratios}
    r.check("the noise is Eq. (10)'s: the contaminated signal deviates from the noise-free one by "
            f"E_c σ_s at 2 % and 20 % (standard deviation within {100 * EQ10_TOLERANCE:g} %)",
            eq10_check(ratios), "std(s_c − s) / (E_c σ_s) = " + "; ".join(
                f"{act} " + ", ".join(f"{x:.3f}" for x in v.values()) for act, v in ratios.items()))
    # Eq. (10) fixes the correlation of s_c with s at 1/sqrt(1 + E_c²) whatever s is, so no
    # number computed from the simulation can test "keeps its shape" / "irregular"
    r.note("2 % noise keeps the signal shape; 20 % makes it irregular",
           "correlation with the noise-free signal "
           + ", ".join(f"{v['0.02']:.4f}" for v in corr.values()) + " at 2 %, "
           + ", ".join(f"{v['0.2']:.3f}" for v in corr.values()) + " at 20 % (standing, jumping, "
           "walking); "
           f"by Eq. (10) it is 1/√(1 + E_c²) = {1 / np.sqrt(1 + 0.02**2):.4f} and "
           f"{1 / np.sqrt(1 + 0.2**2):.3f} for any signal, so it measures the noise level, not "
           "the simulation: \"similar\" and \"irregular\" are readings of Fig. 16")
    r.files.append(write_columns(out / "fig16_time.csv", {"time_s": sim.time_s, **cols}))
    r.files.append(write_json(out / "fig16.json", r.to_dict()))
    return r


def _lost(found: list[bool], snr0: list[float], snr20: list[float], modes: range) -> list[str]:
    return [f"blind identification lost f_b{n + 1} at 20 % ({snr20[n]:.1f} dB over its floor, "
            f"{snr0[n]:.1f} dB clean)" for n in modes if not found[n]]


def _standing_noise_why(found: list[bool], snr0: list[float], snr20: list[float],
                        fb3_over_fb1_db: float) -> str:
    """Why the standing record at 20 % differs from "f_b1, f_b2 remain, f_b3 lost", from its
    numbers (blind finds, SNR over the local floor clean and at 20 %)."""
    parts = _lost(found, snr0, snr20, range(2))
    if found[2]:
        if snr20[2] >= VISIBLE_SNR_DB:
            parts.append(
                f"not a matter of criterion: f_b3 stands {snr20[2]:.1f} dB over its local floor at "
                f"20 % ({snr0[2]:.1f} dB clean), a peak any reading finds; in this standing record "
                + (f"f_b3 is only {-fb3_over_fb1_db:.1f} dB below f_b1" if fb3_over_fb1_db < 0
                   else f"f_b3 stands {fb3_over_fb1_db:.1f} dB above f_b1")
                + " (the ambient force on every "
                "DOF excites the higher modes' accelerations about as strongly as mode 1), so "
                "noise of 20 % of the record's σ does not bury it; the paper's f_b3 must have "
                "been far weaker relative to f_b1, which its stated excitation does not explain")
        else:
            parts.append(f"blind identification still reports f_b3 although it stands only "
                         f"{snr20[2]:.1f} dB over its local floor at 20 % ({snr0[2]:.1f} dB clean)")
    return "; ".join(parts)


def _walking_noise_why(found: list[bool], snr0: list[float], snr20: list[float]) -> str:
    """Why the walker at 20 % differs from "f_b1 remains, f_b2 and f_b3 lost", from its numbers."""
    spread = max(snr20) - min(snr20)
    if spread <= 3.0:
        head = (f"at 20 % all three modes stand within {spread:.1f} dB of each other over their "
                f"local floors ({_fmt(snr20)} dB), so which survives blind is decided by a dB or "
                "two")
    else:
        head = f"at 20 % the modes stand {_fmt(snr20)} dB over their local floors"
    parts = [head + " (found f_b1..3 = " + ", ".join(str(bool(f)) for f in found) + ")"]
    if snr0[1] > snr0[0] and snr0[2] > snr0[0]:
        parts.append(f"clean, this walker's f_b2 and f_b3 stand higher than f_b1 ({_fmt(snr0)} dB), "
                     "where the paper's f_b1 outlasts them")
    return "; ".join(parts)


def fig17(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 17: spectra at noise levels 0/2/5/10/20 %; blind identification per level."""
    from pedsense.studies import plotting as P

    runs = _noise_runs(seed, progress)
    r = StudyResult("fig17", "Influence of measurement noise on the spectra", paper.STATEMENTS["fig17"])
    fig, ax = P.figure(3, 1, width=10, height_per_row=3.0)
    found: dict[str, dict[str, list[bool]]] = {}
    snr: dict[str, dict[str, list[float]]] = {}
    amp_ratio: dict[str, list[float]] = {}
    spectra = {}
    rel3_db = float("nan")  # standing, clean: f_b3 over f_b1 in the pedestrian spectrum (dB)
    for i, act in enumerate(runs):
        found[act], snr[act] = {}, {}
        series = []
        base = None
        for lv, sim in runs[act].items():
            ped, _ = spectra_of(sim, station=None)
            modes = _modes(sim)
            blind, _ = _blind(sim, modes)
            found[act][f"{lv:g}"] = [b is not None for b in blind]
            snr[act][f"{lv:g}"] = [peak_snr_db(ped, f) for f in modes]
            if lv == 0.0:
                base = [peak_amplitude(ped, f) for f in modes]
            if lv == 0.0 and act == "standing":
                rel3_db = 20.0 * np.log10(base[2] / base[0])
            if lv == NOISE_LEVELS[-1] and base is not None:
                amp_ratio[act] = [peak_amplitude(ped, f) / b for f, b in zip(modes, base, strict=True)]
            series.append((f"{lv * 100:g} %", ped))  # every level, as the paper's Fig. 17
            spectra[f"{act}_{lv * 100:g}pct"] = ped
        P.spectrum_panel(ax[i, 0], series[::-1], modes=runs[act][0.0].truth["bridge_frequencies_hz"][:3],
                         log=True, pacing=[2, 4, 6] if act == "walking" else (),
                         title=f"({'abc'[i]}) {act}")
    r.files.append(P.save(fig, out / "fig17.png"))
    r.findings = {"noise_levels": list(NOISE_LEVELS), "blind_found": found, "snr_db": snr,
                  "amplitude_ratio_20pct_over_clean": amp_ratio}
    hi = f"{NOISE_LEVELS[-1]:g}"
    st = found["standing"][hi]
    s0, s20 = snr["standing"]["0"], snr["standing"][hi]
    r.check("standing, 20 %: f_b1 and f_b2 still identified blind, f_b3 lost",
            st[0] and st[1] and not st[2], f"found f_b1..3 = {st}",
            why=_standing_noise_why(st, s0, s20, rel3_db))
    ju = found["jumping"][hi]
    r.check("jumping, 20 %: f_b3 unidentifiable", not ju[2], f"found f_b1..3 = {ju}")
    wa = found["walking"][hi]
    w0, w20 = snr["walking"]["0"], snr["walking"][hi]
    r.check("walking, 20 %: f_b2 and f_b3 lost, f_b1 remains", wa[0] and not wa[1] and not wa[2],
            f"found f_b1..3 = {wa}",
            why=_walking_noise_why(wa, w0, w20))
    r.check("noise does not alter the spectral amplitude at f_b1 (20 %/clean within ±20 %)",
            all(0.8 < v[0] < 1.2 for v in amp_ratio.values()),
            "; ".join(f"{k} {v[0]:.2f}" for k, v in amp_ratio.items()))
    r.files.append(write_spectra(out / "fig17_spectra.csv", spectra))
    r.files.append(write_json(out / "fig17.json", r.to_dict()))
    return r


# ------------------------------------------------------------------ Fig. 18: stiffness
def fig18(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 18: the four §4.4 bridge-stiffness cases."""
    from pedsense.studies import plotting as P

    r = StudyResult("fig18", "Influence of the footbridge frequency (§4.4 cases)",
                    paper.STATEMENTS["fig18"])
    fig, ax = P.figure(3, 2, height_per_row=3.0)
    res: dict[str, Any] = {}
    spectra = {}
    panels = {1: (0, 0, False), 2: (0, 1, False), 3: (1, 0, False), 4: (1, 1, False)}
    normal = simulate(paper_scenario("walking", seed=seed))
    a2_normal = peak_amplitude(spectra_of(normal, station=None)[0], 2.0)
    for case, spec in paper.STIFFNESS_CASES.items():
        sim = simulate(paper_scenario(spec["activity"], seed=seed,
                                      bridge={"flexural_rigidity_Nm2": spec["ei"]}))
        ped, _ = spectra_of(sim, station=None)
        true = sim.truth["bridge_frequencies_hz"][:3]
        modes = _modes(sim)
        idn = _identify(sim)
        blind, fp = match(idn.bridge_frequencies_hz, modes, DETECT_FRACTION), idn.pacing_hz
        res[str(case)] = {
            "activity": spec["activity"], "ei_Nm2": spec["ei"], "fe_hz": true,
            "paper_hz": list(spec["paper_hz"]), "modes_seen_hz": modes,
            "above_nyquist": [f >= ped.nyquist_hz for f in true],
            "paper_method_hz": [paper_bin(ped, f) for f in modes],
            "blind_identified_hz": blind, "blind_pacing_hz": fp,
            "blind_label_near_modes": [_label_near(idn, f) for f in modes],
            "snr_db": _snr(ped, modes, _damping(sim)), "visible": _visible(ped, modes, _damping(sim)),
            "amplitude_pacing_mps2": [peak_amplitude(ped, k * 2.0) for k in (1, 2, 3)],
        }
        spectra[f"case{case}"] = ped
        row, col, _ = panels[case]
        P.spectrum_panel(ax[row, col], [("pedestrian", ped)], modes=true, log=case in (1, 2),
                         pacing=[2, 4, 6] if spec["activity"] == "walking" else (),
                         title=f"Case {case}: {spec['activity']}, EI = {spec['ei']:.4g} N m²"
                               + (" (log)" if case in (1, 2) else ""))
        if case in (3, 4):
            P.spectrum_panel(ax[2, case - 3], [("pedestrian", ped)], modes=true, log=True,
                             pacing=[2, 4, 6], title=f"Case {case}: log scale")
        _tick(progress)
    r.files.append(P.save(fig, out / "fig18.png"))
    r.findings = {"cases": res, "normal_case_amplitude_2hz_mps2": a2_normal}
    fe_err = [abs(f - p) / p for c in res.values() for f, p in zip(c["fe_hz"], c["paper_hz"], strict=True)]
    r.check("the FE bridge reproduces the paper's case frequencies (within 0.05 %)",
            max(fe_err) < 5e-4, f"max deviation {100 * max(fe_err):.3f} %")
    for case in ("1", "2"):
        c = res[case]
        r.check(f"case {case}: f_b1 and f_b2 clearly visible although f_b1 = f_ps; f_b3 above Nyquist",
                c["visible"][0] and c["visible"][1] and c["above_nyquist"][2],
                f"SNR {_fmt(c['snr_db'][:2])} dB; blind {_fmt_hz(c['blind_identified_hz'])}")
    c3 = res["3"]
    r.check("case 3: the first three bridge frequencies visible in the spectrum",
            all(c3["visible"]), f"SNR {_fmt(c3['snr_db'])} dB; blind {_fmt_hz(c3['blind_identified_hz'])}")
    r.check("case 3: amplitude at f_p1 = 2 Hz exceeds the one at f_p2 = 4 Hz",
            c3["amplitude_pacing_mps2"][0] > c3["amplitude_pacing_mps2"][1],
            _fmt(c3["amplitude_pacing_mps2"][:2]))
    c4 = res["4"]
    gain = c4["amplitude_pacing_mps2"][0] / a2_normal
    r.check("case 4: resonance greatly amplifies the 2 Hz line (> 5x the normal case)", gain > 5,
            f"x{gain:.1f}")
    # "the higher footbridge frequencies can still be identified" is the paper reading its plot
    # knowing where the modes are, as in cases 1-3: "visible"; "identification of the
    # fundamental frequency becomes challenging" is about telling it from the pacing line
    # without that knowledge: not reported blind
    r.check("case 4: f_b2 and f_b3 still visible; f_b1 hard to separate from the pacing line "
            "(not reported as a bridge frequency blind)",
            c4["visible"][1] and c4["visible"][2] and c4["blind_identified_hz"][0] is None,
            f"SNR f_b2, f_b3 {_fmt(c4['snr_db'][1:])} dB; blind {_fmt_hz(c4['blind_identified_hz'])}"
            + missed_modes_text(c4["modes_seen_hz"], c4["blind_identified_hz"],
                                c4["blind_label_near_modes"], c4["blind_pacing_hz"], first=1))
    r.files.append(write_spectra(out / "fig18_spectra.csv", spectra))
    r.files.append(write_json(out / "fig18.json", r.to_dict()))
    return r


# ------------------------------------------------------------------ Fig. 19: damping
def _damped_invisible_why(spec, modes: list[float], zetas: list[float], snr_db: list[float],
                          found: list[bool]) -> str:
    """Why a mode at ξ = 1 % is not "visible", from the record: each such mode's level over
    the spectrum around it beside what the same mode alone and noise-free would score."""
    parts = []
    for n, (f, z, v) in enumerate(zip(modes, zetas, snr_db, strict=True)):
        if v >= VISIBLE_SNR_DB:
            continue
        h = z * f
        ref = isolated_mode_snr_db(spec, f, z)
        text = (f"f_b{n + 1} (ξ{n + 1} = {100 * z:.2f} %, Rayleigh damping fitted to ξ at modes 1 "
                f"and 2) is a bump ±{h:.2f} Hz wide (half power) that stands {v:.1f} dB over the "
                f"spectrum 4 to {4 + 1.5 / h:.1f} half-widths away, where the same mode alone and "
                f"noise-free scores {ref:.1f} dB")
        if ref >= VISIBLE_SNR_DB:
            text += ("; a broad bump this low is a judgement call of the plot reader, and "
                     "pedsense's blind identification " + ("reports it" if found[n] else
                                                           "does not report it either"))
        else:
            text += ": so broad a mode cannot reach the visibility threshold at all"
        parts.append(text)
    return "; ".join(parts)


def _walker_damping_why(visible: dict[str, list[bool]], snr_db: dict[str, list[float]],
                        amp_5pct: float, amp_5pct_quiet: float) -> str:
    """Why the walker's f_b1 differs from "visible at ξ = 1 % and 2 %, not at 5 %"."""
    parts = [f"f_b1 is not visible at ξ = {lv} ({snr_db[lv][0]:.1f} dB)" for lv in ("0.01", "0.02")
             if not visible[lv][0]]
    if visible["0.05"][0]:
        text = f"not known: at ξ = 5 % f_b1 stands {snr_db['0.05'][0]:.1f} dB over the spectrum around it"
        if amp_5pct_quiet < 0.1 * amp_5pct:
            text += ("; it is the ambient force's resonance, not the walker's (without the "
                     f"ambient force its amplitude falls from {amp_5pct:.2g} to "
                     f"{amp_5pct_quiet:.2g} m/s²), so its level over the ambient floor does not "
                     "depend on how strong the paper's ambient force was; the paper's reading of "
                     "its plot called it lost")
        else:
            text += (f"; without the ambient force its amplitude is {amp_5pct_quiet:.2g} against "
                     f"{amp_5pct:.2g} m/s², so the walker's own force carries much of it")
        parts.append(text)
    return "; ".join(parts)


def fig19(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 19: Rayleigh damping ξ = 1/2/5 % (and 0 for reference)."""
    from pedsense.studies import plotting as P

    r = StudyResult("fig19", "Influence of footbridge damping", paper.STATEMENTS["fig19"])
    fig, ax = P.figure(3, 1, width=10, height_per_row=3.0)
    amps: dict[str, dict[str, list[float]]] = {}
    found: dict[str, dict[str, list[bool]]] = {}
    visible: dict[str, dict[str, list[bool]]] = {}
    snr: dict[str, dict[str, list[float]]] = {}
    zeta: dict[str, dict[str, list[float]]] = {}
    modes_of: dict[str, dict[str, list[float]]] = {}  # per activity and damping level
    spectra = {}
    for i, act in enumerate(("standing", "jumping", "walking")):
        amps[act], found[act], visible[act], snr[act], zeta[act], modes_of[act] = {}, {}, {}, {}, {}, {}
        series = []
        for xi in DAMPING_RATIOS:
            sim = simulate(paper_scenario(act, seed=seed, bridge={"damping_ratio": xi}))  # type: ignore[arg-type]
            ped, _ = spectra_of(sim, station=None)
            modes = _modes(sim)
            probe = modes + ([2.0, 4.0, 6.0] if act == "walking" else [])
            amps[act][f"{xi:g}"] = [peak_amplitude(ped, f) for f in probe]
            found[act][f"{xi:g}"] = [b is not None for b in _blind(sim, modes)[0]]
            visible[act][f"{xi:g}"] = _visible(ped, modes, _damping(sim))
            snr[act][f"{xi:g}"] = _snr(ped, modes, _damping(sim))
            zeta[act][f"{xi:g}"] = _damping(sim)
            series.append((f"ξ = {xi * 100:g} %", ped))
            spectra[f"{act}_xi{xi:g}"] = ped
            modes_of[act][f"{xi:g}"] = modes
            _tick(progress)
        P.spectrum_panel(ax[i, 0], series, modes=sim.truth["bridge_frequencies_hz"][:3], log=True,
                         pacing=[2, 4, 6] if act == "walking" else (), title=f"({'abc'[i]}) {act}")
    r.files.append(P.save(fig, out / "fig19.png"))
    # control: the walker at ξ = 5 % without the ambient force (what carries f_b1 there?)
    quiet = simulate(paper_scenario("walking", seed=seed, bridge={"damping_ratio": DAMPING_RATIOS[-1]},
                                    ambient_std_N=0.0))
    q_ped, _ = spectra_of(quiet, station=None)
    a_quiet = peak_amplitude(q_ped, _modes(quiet)[0])
    _tick(progress)
    r.findings = {"damping_ratios": list(DAMPING_RATIOS), "amplitudes_mps2": amps, "blind_found": found,
                  "visible": visible, "snr_db": snr, "mode_damping_ratios": zeta,
                  "walking_fb1_amplitude_without_ambient_at_5pct_mps2": a_quiet}
    levels = [f"{x:g}" for x in DAMPING_RATIOS if x > 0]
    for act in ("standing", "jumping"):
        dec = all(_monotone([amps[act][lv][n] for lv in levels], False) for n in range(3))
        r.check(f"{act}: higher damping lowers all three bridge peaks (1 → 2 → 5 %)", dec,
                "; ".join(f"f_b{n + 1}: {_fmt([amps[act][lv][n] for lv in levels])}" for n in range(3)))
        r.check(f"{act}: ξ = 1 %: f_b1..f_b3 remain visible (>= 10 dB over the local floor)",
                all(visible[act]["0.01"]),
                f"visible {visible[act]['0.01']} ({_fmt(snr[act]['0.01'])} dB); "
                f"blind {found[act]['0.01']}",
                why=_damped_invisible_why(spectra[f"{act}_xi0.01"], modes_of[act]["0.01"],
                                          zeta[act]["0.01"], snr[act]["0.01"],
                                          found[act]["0.01"]))
    pace = [amps["walking"][lv][3:] for lv in levels]
    change = [p5 / p1 for p1, p5 in zip(pace[0], pace[-1], strict=True)]
    r.check("walking: the pacing peaks are unaffected by damping (5 %/1 % within ±25 %)",
            all(0.75 < c < 1.25 for c in change), "2/4/6 Hz ratios " + _fmt(change))
    vw = visible["walking"]
    r.check("walking: f_b1 visible at ξ = 1 % and 2 %, not at 5 %",
            vw["0.01"][0] and vw["0.02"][0] and not vw["0.05"][0],
            "visible " + "; ".join(f"ξ={lv}: {vw[lv][0]}" for lv in levels)
            + " | blind " + "; ".join(f"ξ={lv}: {found['walking'][lv][0]}" for lv in levels),
            why=_walker_damping_why(vw, snr["walking"], amps["walking"]["0.05"][0], a_quiet))
    r.files.append(write_spectra(out / "fig19_spectra.csv", spectra))
    r.files.append(write_json(out / "fig19.json", r.to_dict()))
    return r
