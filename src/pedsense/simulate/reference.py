"""A straightforward dense reference implementation of the coupled walking model.

Used to verify the compiled modal kernel and as the benchmark baseline; far
too slow for production use.
"""

from __future__ import annotations

import numpy as np

from pedsense.errors import InputError
from pedsense.model import Footbridge, walking_force, walking_sdof
from pedsense.model.pedestrians import WALKING_HARMONICS
from pedsense.simulate.scenario import Scenario, WalkingConfig

#: Newmark parameters the reference integrates with (average acceleration)
REFERENCE_BETA, REFERENCE_GAMMA = 0.25, 0.5


def _unsupported(sc: Scenario) -> list[str]:
    """Each setting of ``sc`` that :func:`dense_single_walker` would not honour."""
    if len(sc.pedestrians) != 1:
        return [f"{len(sc.pedestrians)} pedestrians (it simulates exactly one)"]
    p = sc.pedestrians[0]
    if not isinstance(p, WalkingConfig):
        return [f"pedestrians[0].activity = {p.activity!r} (it simulates a walker)"]
    bad = []
    if sc.simulation.newmark_beta != REFERENCE_BETA:
        bad.append(f"simulation.newmark_beta = {sc.simulation.newmark_beta:g} "
                   f"(it integrates with {REFERENCE_BETA:g})")
    if sc.simulation.newmark_gamma != REFERENCE_GAMMA:
        bad.append(f"simulation.newmark_gamma = {sc.simulation.newmark_gamma:g} "
                   f"(it integrates with {REFERENCE_GAMMA:g})")
    if sc.noise.level != 0:
        bad.append(f"noise.level = {sc.noise.level:g} (it returns the clean signal)")
    if p.start_time_s != 0:
        bad.append(f"pedestrians[0].start_time_s = {p.start_time_s:g} (it starts at t = 0)")
    if p.direction != 1:
        bad.append(f"pedestrians[0].direction = {p.direction} (it walks from x = 0, direction 1)")
    if p.start_m not in (None, 0.0):
        bad.append(f"pedestrians[0].start_m = {p.start_m:g} (it starts at x = 0)")
    harm = tuple((float(a), float(ph)) for a, ph in p.force_harmonics)
    if harm != tuple(WALKING_HARMONICS):
        bad.append("pedestrians[0].force_harmonics other than the default "
                   "(it uses pedsense.model.pedestrians.WALKING_HARMONICS)")
    fs = sc.simulation.sample_rate_hz
    n_out = int(round(sc.resolved_duration_s() * fs))
    t_last = (n_out - 1) / fs
    leaves = sc.bridge.length_m / p.resolved_speed_mps
    if t_last > leaves * (1 + 1e-12):
        bad.append(f"simulation.duration_s = {sc.resolved_duration_s():g} s outlasts the crossing "
                   f"(the walker leaves the span at {leaves:g} s; it keeps the walker on)")
    return bad


def dense_single_walker(sc: Scenario) -> np.ndarray:
    """Phone acceleration of the scenario's single walker, by a dense physical-DOF solver.

    Deliberately naive and independent of the modal kernel: it assembles the
    bridge + pedestrian mass, damping and stiffness matrices (with the
    convective term) at every step and calls ``numpy.linalg.solve``.

    It supports one walker that starts from x = 0 at t = 0 in direction 1 with the
    default force harmonics and is still on the span at the last sample, integrated
    with Newmark's average acceleration (beta = 1/4, gamma = 1/2), ambient forces as
    the scenario gives them and no measurement noise; any other setting raises
    :class:`~pedsense.errors.InputError` naming it. The result is the coupled solution,
    point-sampled at the output rate whatever ``simulation.solver`` and
    ``simulation.anti_alias`` say (compare it with ``anti_alias = false``).
    """
    bad = _unsupported(sc)
    if bad:
        raise InputError("dense_single_walker does not support " + "; ".join(bad))
    bridge: Footbridge = sc.bridge.build()
    p = sc.pedestrians[0]
    body = walking_sdof(p.mass_kg, p.resolved_pacing_hz)
    speed, fp = p.resolved_speed_mps, p.resolved_pacing_hz
    fs = sc.simulation.sample_rate_hz
    n_out = int(round(sc.resolved_duration_s() * fs))
    dt, sub = sc.resolved_time_step_s()
    free = bridge.free_dofs
    mb, kb, cb = bridge.mass_matrix, bridge.stiffness_matrix, bridge.damping_matrix
    nb = free.size
    n = nb + 1
    rng = np.random.default_rng(sc.ambient.seed)
    amb = rng.standard_normal((n_out, bridge.elements - 1)) * sc.ambient.force_std_N
    vert_free = np.searchsorted(free, np.arange(2, 2 * bridge.elements, 2))
    beta, gamma = REFERENCE_BETA, REFERENCE_GAMMA
    a0, a1 = 1 / (beta * dt**2), gamma / (beta * dt)
    a2, a3 = 1 / (beta * dt), 1 / (2 * beta) - 1
    a4, a5 = gamma / beta - 1, dt / 2 * (gamma / beta - 2)
    x, v, a = np.zeros(n), np.zeros(n), np.zeros(n)
    f0 = np.zeros(nb)
    f0[vert_free] = amb[0]
    a[:nb] = np.linalg.solve(mb, f0)  # at rest, loaded by the first ambient sample
    out = np.zeros(n_out)
    m, c, k = body.mass_kg, body.damping_Nspm, body.stiffness_Npm
    for step in range(1, (n_out - 1) * sub + 1):
        t = step * dt
        pos = min(speed * t, bridge.length_m)
        lc, dlc = bridge.location_vector(pos)
        nv, dnv = lc[free], dlc[free]
        ms = np.zeros((n, n))
        ms[:nb, :nb] = mb
        ms[nb, nb] = m
        cs = np.zeros((n, n))
        cs[:nb, :nb] = cb + c * np.outer(nv, nv)
        cs[:nb, nb] = -c * nv
        cs[nb, :nb] = -c * nv
        cs[nb, nb] = c
        ks = np.zeros((n, n))
        ks[:nb, :nb] = kb + k * np.outer(nv, nv) + c * speed * np.outer(nv, dnv)
        ks[:nb, nb] = -k * nv
        ks[nb, :nb] = -k * nv - c * speed * dnv
        ks[nb, nb] = k
        f = np.zeros(n)
        f[vert_free] = amb[(step - 1) // sub]
        f[:nb] += nv * walking_force(np.array([t]), p.mass_kg, fp)[0]
        rhs = f + ms @ (a0 * x + a2 * v + a3 * a) + cs @ (a1 * x + a4 * v + a5 * a)
        xn = np.linalg.solve(ks + a0 * ms + a1 * cs, rhs)
        an = a0 * (xn - x) - a2 * v - a3 * a
        v = a1 * (xn - x) - a4 * v - a5 * a
        x, a = xn, an
        if step % sub == 0:
            out[step // sub] = -a[nb]
    return out
