"""Scenario 1 (§3.2): a 60 kg pedestrian standing at x = 9.9 m under ambient excitation.

Fig. 4: bridge and pedestrian accelerations and spectra; Fig. 5: what happens
to the spectrum when the pedestrian's damping is artificially reduced.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pedsense.model import BiodynamicSDOF, ambient_forces, standing_sdof
from pedsense.simulate import Scenario, simulate
from pedsense.simulate.solver import Agent, integrate
from pedsense.studies import paper
from pedsense.studies.common import (
    Progress,
    StudyResult,
    peak_amplitude,
    peak_snr_db,
    prominence_db,
    spectra_of,
    write_columns,
    write_json,
    write_spectra,
)
from pedsense.studies.methods import hann_spectrum
from pedsense.studies.scenarios import paper_scenario

#: c̄/c ratios of the Fig. 5 sweep (1 = the realistic Eq. (1) damping)
DAMPING_RATIOS: tuple[float, ...] = (1.0, 0.5, 0.3, 0.2, 0.1, 0.05, 0.03, 0.02, 0.01)


def fig4(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 4: standing pedestrian vs bridge at 9.9 m, time histories and spectra."""
    from pedsense.studies import plotting as P

    sim = simulate(paper_scenario("standing", seed=seed))
    ped, br = spectra_of(sim)
    assert br is not None
    true = sim.truth["bridge_frequencies_hz"][:3]
    coupled = sim.truth["coupled_frequencies_hz"]
    r = StudyResult("fig4", "Standing pedestrian: accelerations and spectra", paper.STATEMENTS["fig4"])
    amp_b = [peak_amplitude(br, f) for f in coupled]
    amp_p = [peak_amplitude(ped, f) for f in coupled]
    fps = paper.STANDING_PEDESTRIAN_HZ
    snr_fps = prominence_db(ped, fps)
    snr_modes = [peak_snr_db(ped, f) for f in coupled]
    r.findings = {
        "true_hz": true, "coupled_hz": coupled,
        "bridge_amplitude_at_modes_mps2": amp_b, "pedestrian_amplitude_at_modes_mps2": amp_p,
        "pedestrian_over_bridge_ratio": [p / b for p, b in zip(amp_p, amp_b, strict=True)],
        "pedestrian_snr_at_modes_db": snr_modes,
        "pedestrian_prominence_at_own_frequency_db": snr_fps,
        "pedestrian_frequency_hz": sim.pedestrian_models[0].frequency_hz,
    }
    r.check("f_b1 amplitude is higher in the pedestrian than in the bridge response",
            amp_p[0] > amp_b[0], f"ratio {amp_p[0] / amp_b[0]:.2f}")
    r.check("f_b2 and f_b3 amplitudes are lower in the pedestrian response (weak low-pass)",
            amp_p[1] < amp_b[1] and amp_p[2] < amp_b[2],
            f"ratios {amp_p[1] / amp_b[1]:.2f}, {amp_p[2] / amp_b[2]:.2f}")
    r.check("all three bridge frequencies are visible (>= 10 dB over the local floor) "
            "in the pedestrian spectrum", all(s >= 10 for s in snr_modes),
            ", ".join(f"{s:.0f} dB" for s in snr_modes))
    r.check("the pedestrian's own 5.741 Hz does not appear (prominence < 6 dB)",
            snr_fps < 6.0, f"{snr_fps:.1f} dB")

    fig, ax = P.figure(3, 2)
    t = sim.time_s
    P.time_panel(ax[0, 0], t, [("bridge x=9.9 m", sim.bridge_acceleration_mps2[0])], tmax=10,
                 title="(a) footbridge acceleration")
    P.time_panel(ax[0, 1], t, [("pedestrian", sim.pedestrian_acceleration_mps2[0])], tmax=10,
                 title="(b) pedestrian acceleration")
    P.spectrum_panel(ax[1, 0], [("bridge", br)], modes=true, title="(c) footbridge spectrum")
    P.spectrum_panel(ax[1, 1], [("pedestrian", ped)], modes=true, title="(d) pedestrian spectrum")
    P.spectrum_panel(ax[2, 0], [("bridge", br)], modes=true, log=True, title="(e) log scale")
    P.spectrum_panel(ax[2, 1], [("pedestrian", ped)], modes=true, log=True, title="(f) log scale")
    r.files.append(P.save(fig, out / "fig4.png"))
    r.files.append(write_columns(out / "fig4_time.csv", {
        "time_s": t, "bridge_acc_mps2": sim.bridge_acceleration_mps2[0],
        "pedestrian_acc_mps2": sim.pedestrian_acceleration_mps2[0]}))
    r.files.append(write_spectra(out / "fig4_spectra.csv", {"bridge": br, "pedestrian": ped}))
    r.files.append(write_json(out / "fig4.json", r.to_dict()))
    if progress:
        progress()
    return r


def standing_with_damping(scenario: Scenario, damping_ratio_scale: float) -> np.ndarray:
    """Phone acceleration of the scenario's standing pedestrian with damping scaled by ``c̄/c``.

    Mirrors :func:`pedsense.simulate.simulate` (same ambient realisation, step, Newmark rule,
    solver settings and anti-aliasing) with a custom :class:`BiodynamicSDOF`.
    """
    bridge = scenario.bridge.build()
    cfg = scenario.simulation
    fs = cfg.sample_rate_hz
    n_out = int(round(scenario.resolved_duration_s() * fs))
    dt, sub = scenario.resolved_time_step_s()
    n_steps = (n_out - 1) * sub
    rng = np.random.default_rng(scenario.ambient.seed)
    amb = ambient_forces(n_out, bridge.elements - 1, scenario.ambient.force_std_N, rng)
    p = scenario.pedestrians[0]
    base = standing_sdof(p.mass_kg)
    model = BiodynamicSDOF(base.mass_kg, base.damping_Nspm * damping_ratio_scale, base.stiffness_Npm)
    n = n_steps + 1
    agent = Agent(model, np.full(n, p.position_m), np.zeros(n), np.ones(n, bool), np.zeros(n))
    res = integrate(bridge, [agent], dt=dt, substeps=sub, n_out=n_out, ambient_N=amb,
                    solver=cfg.solver, anti_alias=cfg.anti_alias, beta=cfg.newmark_beta,
                    gamma=cfg.newmark_gamma, tolerance_N=cfg.tolerance_N,
                    relative_tolerance=cfg.relative_tolerance,
                    max_iterations=cfg.max_iterations)
    return 0.0 - res.pedestrian_acceleration[0]


def fig5(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 5: spectral amplitude vs frequency and c̄/c (pedestrian damping sweep)."""
    from pedsense.studies import plotting as P

    sc = paper_scenario("standing", seed=seed)
    sim = simulate(sc)
    coupled = sim.truth["coupled_frequencies_hz"]
    fs = sc.simulation.sample_rate_hz
    fps = standing_sdof(paper.PEDESTRIAN_MASS_KG).frequency_hz
    specs = []
    for ratio in DAMPING_RATIOS:
        specs.append(hann_spectrum(standing_with_damping(sc, ratio), fs))
        if progress:
            progress()
    f = specs[0].frequency_hz
    amp = np.array([s.amplitude for s in specs])
    a_fb1 = [peak_amplitude(s, coupled[0]) for s in specs]
    # the body resonance: strongest response near f_ps (coupling moves it a little)
    a_fps = [peak_amplitude(s, fps, 0.4) for s in specs]
    snr_fps = [prominence_db(s, fps, 0.4) for s in specs]
    r = StudyResult("fig5", "Standing pedestrian: damping sweep c̄/c", paper.STATEMENTS["fig5"])
    r.findings = {
        "damping_ratio_scale": list(DAMPING_RATIOS),
        "pedestrian_damping_ratio": [standing_sdof(60).damping_ratio * x for x in DAMPING_RATIOS],
        "amplitude_at_fb1_mps2": a_fb1, "amplitude_near_fps_mps2": a_fps,
        "prominence_at_fps_db": snr_fps, "pedestrian_frequency_hz": fps,
    }
    change_fb1_db = float(20 * np.log10(max(a_fb1) / min(a_fb1)))
    change_fps_db = float(20 * np.log10(a_fps[-1] / a_fps[0]))
    r.findings.update(change_at_fb1_db=change_fb1_db, change_at_fps_db=change_fps_db)
    r.check("at the realistic damping (c̄/c = 1) no peak at f_ps (prominence < 6 dB)",
            snr_fps[0] < 6.0, f"{snr_fps[0]:.1f} dB")
    r.check("a resonance peak emerges at f_ps as damping is reduced (prominence >= 10 dB at "
            "the lowest c̄/c)", snr_fps[-1] >= 10.0,
            f"{snr_fps[-1]:.1f} dB at c̄/c = {DAMPING_RATIOS[-1]}")
    r.check("the amplitude at f_b1 changes much less than the one at f_ps (in dB, less than half)",
            change_fb1_db < 0.5 * change_fps_db,
            f"f_b1 {change_fb1_db:+.1f} dB (max/min {max(a_fb1) / min(a_fb1):.2f}) vs f_ps "
            f"{change_fps_db:+.1f} dB")

    fig, ax = P.figure(1, 2, height_per_row=4.0)
    m = f <= 10.0
    y = np.arange(len(DAMPING_RATIOS))
    pc = ax[0, 0].pcolormesh(f[m], y, np.log10(amp[:, m]), shading="nearest", cmap="viridis")
    ax[0, 0].set_yticks(y, [f"{x:g}" for x in DAMPING_RATIOS])
    ax[0, 0].set_xlabel("Frequency (Hz)")
    ax[0, 0].set_ylabel("c̄_ps / c_ps")
    ax[0, 0].set_title("log10 spectral amplitude (m/s²)", fontsize=9)
    fig.colorbar(pc, ax=ax[0, 0])
    P.mark(ax[0, 0], [coupled[0]], fmax=10)
    ax[0, 0].axvline(fps, color="w", ls=":", lw=0.8)
    P.spectrum_panel(ax[0, 1], [(f"c̄/c={x:g}", s) for x, s in zip(DAMPING_RATIOS, specs, strict=True)
                                if x in (1.0, 0.1, 0.01)], modes=[coupled[0]], log=True, fmax=10,
                     title="selected ratios; f_ps dotted")
    ax[0, 1].axvline(fps, color="k", ls=":", lw=0.8)
    r.files.append(P.save(fig, out / "fig5.png"))
    cols = {"frequency_hz": f[m]}
    cols.update({f"amp_ratio_{x:g}": a[m] for x, a in zip(DAMPING_RATIOS, amp, strict=True)})
    r.files.append(write_columns(out / "fig5_map.csv", cols))
    r.files.append(write_json(out / "fig5.json", r.to_dict()))
    return r
