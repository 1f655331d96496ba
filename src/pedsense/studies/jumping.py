"""Scenario 2 (§3.3): a single jump at x = 9.9 m during 0-0.5 s, then standing.

Fig. 7: accelerations; Fig. 8: spectra (vs standing); Fig. 9: jump position.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pedsense.simulate import simulate
from pedsense.studies import paper
from pedsense.studies.common import (
    Progress,
    StudyResult,
    peak_amplitude,
    peak_snr_db,
    spectra_of,
    write_columns,
    write_json,
    write_spectra,
)
from pedsense.studies.scenarios import paper_scenario

JUMP_POSITIONS_M: tuple[float, ...] = (3.3, 6.6, 13.2, 16.5)


def fig7(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 7: bridge (9.9 m) and jumping-pedestrian accelerations."""
    from pedsense.studies import plotting as P

    jump = simulate(paper_scenario("jumping", seed=seed))
    stand = simulate(paper_scenario("standing", seed=seed))
    pk = {
        "bridge_jumping": float(np.abs(jump.bridge_acceleration_mps2[0]).max()),
        "pedestrian_jumping": float(np.abs(jump.pedestrian_acceleration_mps2[0]).max()),
        "bridge_standing": float(np.abs(stand.bridge_acceleration_mps2[0]).max()),
        "pedestrian_standing": float(np.abs(stand.pedestrian_acceleration_mps2[0]).max()),
    }
    late = jump.time_s >= 2.0
    rms_late = {
        "bridge": float(np.std(jump.bridge_acceleration_mps2[0][late])),
        "pedestrian": float(np.std(jump.pedestrian_acceleration_mps2[0][late])),
    }
    r = StudyResult("fig7", "Jumping pedestrian: accelerations", paper.STATEMENTS["fig7"])
    r.findings = {"peak_abs_acceleration_mps2": pk, "rms_after_2s_mps2": rms_late,
                  "jump_force_peak_N": float(jump.contact_force_N[0].max())}
    r.check("jumping increases the vibration amplitude (pedestrian peak vs standing)",
            pk["pedestrian_jumping"] > 2 * pk["pedestrian_standing"],
            f"{pk['pedestrian_jumping']:.3g} vs {pk['pedestrian_standing']:.3g} m/s²")
    r.check("after the jump the pedestrian's response is slightly higher than the bridge's (RMS, t >= 2 s)",
            rms_late["pedestrian"] > rms_late["bridge"],
            f"RMS {rms_late['pedestrian']:.3g} vs {rms_late['bridge']:.3g} m/s²")
    fig, ax = P.figure(2, 1, width=10)
    P.time_panel(ax[0, 0], jump.time_s, [("bridge x=9.9 m", jump.bridge_acceleration_mps2[0])],
                 title="(a) footbridge")
    P.time_panel(ax[1, 0], jump.time_s, [("pedestrian", jump.pedestrian_acceleration_mps2[0])],
                 title="(b) pedestrian")
    r.files.append(P.save(fig, out / "fig7.png"))
    r.files.append(write_columns(out / "fig7_time.csv", {
        "time_s": jump.time_s, "bridge_acc_mps2": jump.bridge_acceleration_mps2[0],
        "pedestrian_acc_mps2": jump.pedestrian_acceleration_mps2[0],
        "contact_force_N": jump.contact_force_N[0]}))
    r.files.append(write_json(out / "fig7.json", r.to_dict()))
    if progress:
        progress()
    return r


def fig8(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 8: spectra of bridge and jumping pedestrian (lin/log), vs the standing case."""
    from pedsense.studies import plotting as P

    jump = simulate(paper_scenario("jumping", seed=seed))
    stand = simulate(paper_scenario("standing", seed=seed))
    pj, bj = spectra_of(jump)
    ps, _ = spectra_of(stand)
    assert bj is not None
    true = jump.truth["bridge_frequencies_hz"][:3]
    coupled = jump.truth["coupled_frequencies_hz"]
    aj = [peak_amplitude(pj, f) for f in coupled]
    a_s = [peak_amplitude(ps, f) for f in coupled]
    ab = [peak_amplitude(bj, f) for f in coupled]
    r = StudyResult("fig8", "Jumping pedestrian: spectra", paper.STATEMENTS["fig8"])
    gain = [a / b for a, b in zip(aj, a_s, strict=True)]
    ped_over_bridge = [a / b for a, b in zip(aj, ab, strict=True)]
    r.findings = {"coupled_hz": coupled, "jumping_amplitude_mps2": aj, "standing_amplitude_mps2": a_s,
                  "bridge_amplitude_mps2": ab, "jumping_over_standing": gain,
                  "pedestrian_over_bridge": ped_over_bridge}
    r.check("the jump raises the spectral amplitude at f_b1 significantly (> 3x standing)",
            gain[0] > 3, f"x{gain[0]:.1f}")
    r.check("f_b2 and f_b3 stay nearly unchanged vs standing (within a factor 1.5)",
            all(1 / 1.5 < g < 1.5 for g in gain[1:]), f"x{gain[1]:.2f}, x{gain[2]:.2f}")
    r.check("attenuation above 10 Hz: pedestrian/bridge amplitude < 1 at f_b2 and f_b3",
            ped_over_bridge[1] < 1 and ped_over_bridge[2] < 1,
            f"{ped_over_bridge[1]:.2f}, {ped_over_bridge[2]:.2f}")
    fig, ax = P.figure(1, 2, height_per_row=3.5)
    series = [("bridge x=9.9 m", bj), ("pedestrian", pj)]
    P.spectrum_panel(ax[0, 0], series, modes=true, title="(a) linear scale")
    P.spectrum_panel(ax[0, 1], series, modes=true, log=True, title="(b) log scale")
    r.files.append(P.save(fig, out / "fig8.png"))
    r.files.append(write_spectra(out / "fig8_spectra.csv",
                                 {"bridge": bj, "pedestrian_jumping": pj, "pedestrian_standing": ps}))
    r.files.append(write_json(out / "fig8.json", r.to_dict()))
    if progress:
        progress()
    return r


def fig9(out: Path, seed: int = 0, progress: Progress = None) -> StudyResult:
    """Fig. 9: jumping at 3.3, 6.6, 13.2, 16.5 m (bridge recorded at the same point)."""
    from pedsense.studies import plotting as P

    r = StudyResult("fig9", "Jumping pedestrian at four positions", paper.STATEMENTS["fig9"])
    fig, ax = P.figure(2, 2, height_per_row=3.2)
    spectra = {}
    amp: dict[str, list[float]] = {}
    amp_b: dict[str, list[float]] = {}
    snr: dict[str, list[float]] = {}
    for i, x in enumerate(JUMP_POSITIONS_M):
        sim = simulate(paper_scenario("jumping", seed=seed, position_m=x))
        ped, br = spectra_of(sim)
        assert br is not None
        coupled = sim.truth["coupled_frequencies_hz"]
        amp[f"{x:g}"] = [peak_amplitude(ped, f) for f in coupled]
        amp_b[f"{x:g}"] = [peak_amplitude(br, f) for f in coupled]
        snr[f"{x:g}"] = [peak_snr_db(ped, f) for f in coupled]
        spectra[f"bridge_{x:g}m"] = br
        spectra[f"pedestrian_{x:g}m"] = ped
        P.spectrum_panel(ax[i // 2, i % 2], [("bridge", br), ("pedestrian", ped)],
                         modes=sim.truth["bridge_frequencies_hz"][:3], log=True,
                         title=f"({'abcd'[i]}) jumping at x = {x:g} m")
        if progress:
            progress()
    r.files.append(P.save(fig, out / "fig9.png"))
    fb1 = [amp[f"{x:g}"][0] for x in JUMP_POSITIONS_M]
    fb2 = {k: v[1] for k, v in amp.items()}
    r.findings = {"positions_m": list(JUMP_POSITIONS_M), "pedestrian_amplitude_mps2": amp,
                  "bridge_amplitude_mps2": amp_b, "pedestrian_snr_db": snr}
    r.check("f_b1 amplitude increases towards midspan (monotone over 3.3 → 16.5 m)",
            bool(np.all(np.diff(fb1) > 0)), ", ".join(f"{a:.3g}" for a in fb1))
    ratio = fb2["16.5"] / fb2["6.6"]
    r.check("at 16.5 m (node of mode 2) f_b2 is far weaker than at 6.6 m (< 1/10)",
            ratio < 0.1, f"A(16.5)/A(6.6) = {ratio:.3g}; SNR {snr['16.5'][1]:.0f} dB vs "
            f"{snr['6.6'][1]:.0f} dB")
    att = {k: [amp[k][n] / amp_b[k][n] for n in (1, 2)] for k in amp}
    r.findings["pedestrian_over_bridge_above_10hz"] = att
    r.check("attenuation above 10 Hz at every position: pedestrian/bridge < 1 at f_b3 (and at "
            "f_b2 off its node)", all(v[1] < 1 and (k == "16.5" or v[0] < 1) for k, v in att.items()),
            "; ".join(f"{k} m: {v[0]:.2f}, {v[1]:.2f}" for k, v in att.items()))
    r.files.append(write_spectra(out / "fig9_spectra.csv", spectra))
    r.files.append(write_json(out / "fig9.json", r.to_dict()))
    return r
