"""Scenario 3 (§3.4): a 60 kg pedestrian crossing at the normal gait (2.0 Hz, 1.5 m/s).

Fig. 11: the walking force (Eq. 4) and its spectrum; Fig. 12: the excitation
at the node x = 9.9 m; Fig. 13: accelerations and spectra, camel humps.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pedsense.model import ambient_forces, jumping_force, walking_force
from pedsense.simulate import simulate
from pedsense.studies import paper
from pedsense.studies.common import (
    Progress,
    StudyResult,
    hump_pair,
    peak_amplitude,
    spectra_of,
    write_columns,
    write_json,
    write_spectra,
)
from pedsense.studies.methods import hann_spectrum, local_maxima
from pedsense.studies.scenarios import paper_scenario

PACING_HZ = 2.0
SPEED_MPS = 1.5


def fig11(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 11: the Eq. (4) walking force (no interaction) and its spectrum."""
    from pedsense.studies import plotting as P

    fs = paper.SAMPLE_RATE_HZ
    t = np.arange(int(paper.DURATION_S * fs)) / fs
    force = walking_force(t, paper.PEDESTRIAN_MASS_KG, PACING_HZ)
    spec = hann_spectrum(force, fs)
    f, a = spec.frequency_hz, spec.amplitude
    pk = local_maxima(a)
    pk = pk[f[pk] >= 0.5]
    top = np.sort(f[pk[np.argsort(a[pk])[-3:]]])
    r = StudyResult("fig11", "Walking force and its spectrum", paper.STATEMENTS["fig11"])
    r.findings = {"top3_peaks_hz": top, "amplitudes_N": [peak_amplitude(spec, k * PACING_HZ)
                                                          for k in (1, 2, 3)],
                  "force_min_N": float(force.min()), "force_max_N": float(force.max())}
    r.check("the three strongest lines are at 2, 4 and 6 Hz (within one bin)",
            bool(np.all(np.abs(top - np.array([2, 4, 6])) <= spec.resolution_hz)),
            ", ".join(f"{x:.3f}" for x in top) + " Hz")
    fig, ax = P.figure(1, 2, height_per_row=3.2)
    P.time_panel(ax[0, 0], t, [("F_pw", force)], tmax=5, ylabel="Force (N)",
                 title="(a) walking force (first 5 s)")
    P.spectrum_panel(ax[0, 1], [("F_pw", spec)], pacing=[2, 4, 6], fmax=10, fmin=0.5,
                     title="(b) spectrum")
    ax[0, 1].set_ylabel("Amplitude (N)")
    r.files.append(P.save(fig, out / "fig11.png"))
    r.files.append(write_columns(out / "fig11_force.csv", {"time_s": t, "force_N": force}))
    r.files.append(write_json(out / "fig11.json", r.to_dict()))
    if progress:
        progress()
    return r


def node_excitation(sim, node_x_m: float) -> tuple[np.ndarray, np.ndarray]:
    """(pedestrian share, ambient share) of the vertical force at the node ``node_x_m``.

    The contact force is distributed to the nodes by the Hermitian shape functions
    (Eq. 7); the ambient force is regenerated from the scenario's seed exactly as
    :func:`pedsense.simulate.simulate` draws it.
    """
    sc = sim.scenario
    bridge = sc.bridge.build()
    node = int(round(node_x_m / bridge.element_length_m))
    x = sim.pedestrian_position_m[0]
    share = np.array([bridge.location_vector(xi)[0][2 * node] if np.isfinite(xi) else 0.0 for xi in x])
    ped = share * sim.contact_force_N[0]
    rng = np.random.default_rng(sc.ambient.seed)
    amb = ambient_forces(sim.time_s.size, bridge.elements - 1, sc.ambient.force_std_N, rng)
    return ped, amb[:, node - 1]


def fig12(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 12: walking + ambient excitation at x = 9.9 m."""
    from pedsense.studies import plotting as P

    sim = simulate(paper_scenario("walking", seed=seed))
    ped, amb = node_excitation(sim, paper.POSITION_M)
    total = ped + amb
    t = sim.time_s
    t_peak = float(t[np.argmax(total)])
    idle = (t < 4.4) | (t > 8.8)
    jump_peak = float(jumping_force(np.linspace(0, 0.5, 501), paper.PEDESTRIAN_MASS_KG).max())
    r = StudyResult("fig12", "Walking and ambient excitation at x = 9.9 m", paper.STATEMENTS["fig12"])
    r.findings = {"peak_time_s": t_peak, "peak_N": float(total.max()),
                  "max_abs_outside_4p4_8p8_s_N": float(np.abs(total[idle]).max()),
                  "max_abs_ambient_N": float(np.abs(amb).max()), "jumping_force_peak_N": jump_peak,
                  "walker_at_9p9_s": paper.POSITION_M / SPEED_MPS}
    r.check("the peak occurs while the walker is near x = 9.9 m (6.6 s ± one step of 0.5 s)",
            abs(t_peak - paper.POSITION_M / SPEED_MPS) <= 0.5, f"{t_peak:.3f} s (paper 6.604 s)")
    r.check("outside 4.4-8.8 s only the ambient force remains (|F| < 6 N)",
            r.findings["max_abs_outside_4p4_8p8_s_N"] < 6.0,
            f"max |F| = {r.findings['max_abs_outside_4p4_8p8_s_N']:.2f} N")
    r.check("the peak is smaller than the jumping force's", total.max() < jump_peak,
            f"{total.max():.0f} N vs {jump_peak:.0f} N")
    fig, ax = P.figure(1, 1, width=10, height_per_row=3.2)
    P.time_panel(ax[0, 0], t, [("walking + ambient at x = 9.9 m", total)], ylabel="Force (N)",
                 title="Excitation at the node x = 9.9 m")
    r.files.append(P.save(fig, out / "fig12.png"))
    r.files.append(write_columns(out / "fig12_force.csv", {"time_s": t, "pedestrian_N": ped,
                                                           "ambient_N": amb, "total_N": total}))
    r.files.append(write_json(out / "fig12.json", r.to_dict()))
    if progress:
        progress()
    return r


def fig13(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 13: walking pedestrian and bridge (9.9 m): accelerations, spectra, camel humps."""
    from pedsense.studies import plotting as P

    sc = paper_scenario("walking", seed=seed)
    sim = simulate(sc)
    ped, br = spectra_of(sim)
    assert br is not None
    true = sim.truth["bridge_frequencies_hz"][:3]
    span = sc.bridge.length_m
    pacing = [PACING_HZ * k for k in (1, 2, 3)]
    a_pace_p = [peak_amplitude(ped, f) for f in pacing]
    a_mode_p = [peak_amplitude(ped, f) for f in true]
    a_pace_b = [peak_amplitude(br, f) for f in pacing]
    a_mode_b = [peak_amplitude(br, f) for f in true]
    # humps: look on an 8x zero-padded spectrum (interpolation only, same resolution)
    fine = hann_spectrum_padded(sim.pedestrian_acceleration_mps2[0], sim.sample_rate_hz)
    humps = {n: hump_pair(fine, true[n - 1], n * SPEED_MPS / (2 * span)) for n in (2, 3)}
    r = StudyResult("fig13", "Walking pedestrian: accelerations, spectra, camel humps",
                    paper.STATEMENTS["fig13"])
    r.findings = {"true_hz": true, "pacing_hz": pacing,
                  "pedestrian_amplitude_at_pacing_mps2": a_pace_p,
                  "pedestrian_amplitude_at_modes_mps2": a_mode_p,
                  "bridge_amplitude_at_pacing_mps2": a_pace_b,
                  "bridge_amplitude_at_modes_mps2": a_mode_b, "humps": humps}
    r.check("bridge spectrum: pacing lines stronger than the bridge peaks (each of 2/4/6 Hz above "
            "f_b2 and f_b3)", min(a_pace_b) > max(a_mode_b[1:]),
            f"min pacing {min(a_pace_b):.3g} vs max(f_b2, f_b3) {max(a_mode_b[1:]):.3g} m/s²")
    r.check("pedestrian spectrum: pacing harmonics stronger than f_b2 and f_b3",
            min(a_pace_p) > max(a_mode_p[1:]),
            f"min pacing {min(a_pace_p):.3g} vs max(f_b2, f_b3) {max(a_mode_p[1:]):.3g} m/s²")
    for n in (2, 3):
        h = humps[n]
        ok = h is not None and h["straddles_mode"] and h["trough_amplitude"] < min(
            h["left_amplitude"], h["right_amplitude"])
        meas = "no pair found" if h is None else (
            f"{h['left_hz']:.3f} / {h['right_hz']:.3f} Hz around {true[n - 1]:.3f} Hz; half split "
            f"{h['half_split_hz']:.3f} Hz vs n v/(2L) = {h['theory_half_split_hz']:.3f} Hz")
        r.check(f"camel hump at f_b{n}: two peaks straddling the mode with a trough between", ok, meas)
    fig, ax = P.figure(3, 2)
    t = sim.time_s
    P.time_panel(ax[0, 0], t, [("bridge x=9.9 m", sim.bridge_acceleration_mps2[0])],
                 title="(a) footbridge acceleration")
    P.time_panel(ax[0, 1], t, [("pedestrian", sim.pedestrian_acceleration_mps2[0])],
                 title="(b) pedestrian acceleration")
    P.spectrum_panel(ax[1, 0], [("bridge", br)], modes=true, pacing=pacing, title="(c) footbridge")
    P.spectrum_panel(ax[1, 1], [("pedestrian", ped)], modes=true, pacing=pacing, title="(d) pedestrian")
    P.spectrum_panel(ax[2, 0], [("bridge", br)], modes=true, log=True, title="(e) log scale")
    P.spectrum_panel(ax[2, 1], [("pedestrian", ped)], modes=true, log=True, title="(f) log scale")
    r.files.append(P.save(fig, out / "fig13.png"))
    fig, ax = P.figure(1, 2, height_per_row=3.2)
    for i, n in enumerate((2, 3)):
        fn = true[n - 1]
        d = n * SPEED_MPS / (2 * span)
        P.spectrum_panel(ax[0, i], [("pedestrian (8x zero-padded)", fine), ("pedestrian", ped)],
                         fmin=fn - 0.6, fmax=fn + 0.6, title=f"camel hump at f_b{n}")
        P.mark(ax[0, i], [fn], labels=[f"$f_{{b{n}}}$"], fmax=fn + 0.6)
        for s in (-1, 1):
            ax[0, i].axvline(fn + s * d, color="tab:purple", ls=":", lw=0.8)
    r.files.append(P.save(fig, out / "fig13_humps.png"))
    r.files.append(write_columns(out / "fig13_time.csv", {
        "time_s": t, "bridge_acc_mps2": sim.bridge_acceleration_mps2[0],
        "pedestrian_acc_mps2": sim.pedestrian_acceleration_mps2[0],
        "pedestrian_position_m": sim.pedestrian_position_m[0]}))
    r.files.append(write_spectra(out / "fig13_spectra.csv", {"bridge": br, "pedestrian": ped}))
    r.files.append(write_json(out / "fig13.json", r.to_dict()))
    if progress:
        progress()
    return r


def hann_spectrum_padded(x: np.ndarray, fs: float, factor: int = 8):
    """The paper's Hann spectrum, zero-padded ``factor`` times (a finer grid, not more resolution)."""
    from pedsense.signal import spectrum

    return spectrum(x, fs, kind="amplitude", window="hann", detrend="constant", zero_pad=factor)
