"""Compiled time-stepping kernels (numba) for pedestrian-footbridge interaction.

The bridge is integrated in its full modal basis (all FE modes kept, so the
transformation is exact, not a truncation): with mass-normalised modes and
Rayleigh damping the bridge matrices are diagonal, and each pedestrian couples
through the modal shape vector phi(x) = Phi^T L_c(x) at its contact point.

Both kernels use Newmark-beta (average acceleration by default) and enforce
the equations of motion at t_{n+1}. Units: SI; deflection and forces positive
downward.

Pedestrian i (mass m, damping c, stiffness k) couples through the contact
deflection u = phi^T eta and velocity u' = phi^T eta' + v phi_x^T eta (the
convective term v N'^T q of a moving contact):

    m z'' + c (z' - u') + k (z - u) = 0
    F_c = F_ext + k (z - u) + c (z' - u')   (force on the bridge)
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, fastmath=True, error_model="numpy")
def _contact_shape(x, elem_len, n_elem, phi_full, out_phi, out_dphi):
    """Fill modal deflection and slope vectors at position x (Hermitian interpolation)."""
    e = int(x / elem_len)
    if e >= n_elem:
        e = n_elem - 1
    if e < 0:
        e = 0
    xi = (x - e * elem_len) / elem_len
    le = elem_len
    n0 = 1.0 - 3.0 * xi * xi + 2.0 * xi**3
    n1 = le * (xi - 2.0 * xi * xi + xi**3)
    n2 = 3.0 * xi * xi - 2.0 * xi**3
    n3 = le * (-xi * xi + xi**3)
    d0 = (-6.0 * xi + 6.0 * xi * xi) / le
    d1 = 1.0 - 4.0 * xi + 3.0 * xi * xi
    d2 = (6.0 * xi - 6.0 * xi * xi) / le
    d3 = -2.0 * xi + 3.0 * xi * xi
    g = 2 * e
    nm = phi_full.shape[1]
    for j in range(nm):
        a = phi_full[g, j]
        b = phi_full[g + 1, j]
        c = phi_full[g + 2, j]
        d = phi_full[g + 3, j]
        out_phi[j] = n0 * a + n1 * b + n2 * c + n3 * d
        out_dphi[j] = d0 * a + d1 * b + d2 * c + d3 * d


@njit(cache=True, fastmath=True, error_model="numpy")
def _solve_small(a, b):
    """Solve a small dense system a x = b in place (Gaussian elimination, partial pivoting)."""
    n = b.shape[0]
    for col in range(n):
        piv = col
        best = abs(a[col, col])
        for r in range(col + 1, n):
            if abs(a[r, col]) > best:
                best = abs(a[r, col])
                piv = r
        if piv != col:
            for cc in range(n):
                tmp = a[col, cc]
                a[col, cc] = a[piv, cc]
                a[piv, cc] = tmp
            tmp = b[col]
            b[col] = b[piv]
            b[piv] = tmp
        for r in range(col + 1, n):
            f = a[r, col] / a[col, col]
            if f != 0.0:
                for cc in range(col, n):
                    a[r, cc] -= f * a[col, cc]
                b[r] -= f * b[col]
    for r in range(n - 1, -1, -1):
        s = b[r]
        for cc in range(r + 1, n):
            s -= a[r, cc] * b[cc]
        b[r] = s / a[r, r]
    return b


@njit(cache=True, fastmath=True, error_model="numpy")
def run_kernel(
    coupled,
    omega2,
    cdiag,
    phi_full,
    elem_len,
    n_elem,
    dt,
    beta,
    gamma,
    n_steps,
    substeps,
    amb_modal,
    ped_m,
    ped_c,
    ped_k,
    ped_x,
    ped_v,
    ped_on,
    ped_f,
    station_phi,
    eta,
    etad,
    z,
    zd,
    atol,
    rtol,
    max_iter,
    out_eta,
    out_etad,
    out_etadd,
    out_z,
    out_zd,
    out_zdd,
    out_fc,
    out_iters,
    fine_zdd,
    fine_sacc,
):
    """Integrate ``n_steps`` steps; write every ``substeps``-th state to the ``out_*`` arrays.

    ``coupled`` selects the fully coupled solve (Sherman-Morrison-Woodbury on
    the diagonal modal bridge plus one rank-1 term per pedestrian on the span)
    or the uncoupled iterative scheme (bridge and pedestrians solved in turn,
    contact force iterated to |dF| <= atol + rtol |F|).

    ``fine_zdd`` (P, n_steps + 1) and ``fine_sacc`` (S, n_steps + 1) receive the
    pedestrian and station accelerations at every step (for anti-aliased
    sampling); pass arrays with zero columns to skip them.

    Returns the number of the first step that failed to converge (iterative),
    or -1 when every step converged.
    """
    nm = omega2.shape[0]
    npd = ped_m.shape[0]
    a0 = 1.0 / (beta * dt * dt)
    a1 = gamma / (beta * dt)
    a2 = 1.0 / (beta * dt)
    a3 = 1.0 / (2.0 * beta) - 1.0
    a4 = gamma / beta - 1.0
    a5 = dt / 2.0 * (gamma / beta - 2.0)
    kd = a0 + a1 * cdiag + omega2
    inv_kd = 1.0 / kd

    phi = np.zeros((npd, nm))
    dphi = np.zeros((npd, nm))
    g = np.zeros((npd, nm))
    w = np.zeros((npd, nm))
    r = np.zeros(npd)
    s = np.zeros(npd)
    h = np.zeros(npd)
    d = np.zeros(npd)
    az = np.zeros(npd)
    bz = np.zeros(npd)
    fguess = np.zeros(npd)
    fnew = np.zeros(npd)
    aeta = np.zeros(nm)
    beta_v = np.zeros(nm)
    rhs = np.zeros(nm)
    y = np.zeros(nm)
    smat = np.zeros((npd, npd))
    sv = np.zeros(npd)

    # ---- initial accelerations from the equations of motion at t = 0
    etadd = np.zeros(nm)
    zdd = np.zeros(npd)
    fc = np.zeros(npd)
    for i in range(npd):
        if ped_on[i, 0]:
            _contact_shape(ped_x[i, 0], elem_len, n_elem, phi_full, phi[i], dphi[i])
        else:
            phi[i, :] = 0.0
            dphi[i, :] = 0.0
    for j in range(nm):
        etadd[j] = amb_modal[0, j] - cdiag[j] * etad[j] - omega2[j] * eta[j]
    for i in range(npd):
        u = 0.0
        ud = 0.0
        for j in range(nm):
            u += phi[i, j] * eta[j]
            ud += phi[i, j] * etad[j] + ped_v[i, 0] * dphi[i, j] * eta[j]
        fint = ped_k[i] * (z[i] - u) + ped_c[i] * (zd[i] - ud)
        zdd[i] = -fint / ped_m[i]
        fc[i] = ped_f[i, 0] + fint
        for j in range(nm):
            etadd[j] += phi[i, j] * fc[i]

    for j in range(nm):
        out_eta[0, j] = eta[j]
        out_etad[0, j] = etad[j]
        out_etadd[0, j] = etadd[j]
    for i in range(npd):
        out_z[i, 0] = z[i]
        out_zd[i, 0] = zd[i]
        out_zdd[i, 0] = zdd[i]
        out_fc[i, 0] = fc[i] if ped_on[i, 0] else 0.0
    if fine_zdd.shape[1] > 0:
        for i in range(npd):
            fine_zdd[i, 0] = zdd[i]
        for q in range(station_phi.shape[0]):
            acc = 0.0
            for j in range(nm):
                acc += station_phi[q, j] * etadd[j]
            fine_sacc[q, 0] = acc
    failed = -1

    for n in range(n_steps):
        k1 = n + 1
        hold = n // substeps
        for j in range(nm):
            aeta[j] = a0 * eta[j] + a2 * etad[j] + a3 * etadd[j]
            beta_v[j] = a1 * eta[j] + a4 * etad[j] + a5 * etadd[j]
        for i in range(npd):
            az[i] = a0 * z[i] + a2 * zd[i] + a3 * zdd[i]
            bz[i] = a1 * z[i] + a4 * zd[i] + a5 * zdd[i]
            d[i] = a0 * ped_m[i] + a1 * ped_c[i] + ped_k[i]
            if ped_on[i, k1]:
                _contact_shape(ped_x[i, k1], elem_len, n_elem, phi_full, phi[i], dphi[i])
            else:
                for j in range(nm):
                    phi[i, j] = 0.0
                    dphi[i, j] = 0.0

        if coupled:
            for j in range(nm):
                rhs[j] = amb_modal[hold, j] + aeta[j] + cdiag[j] * beta_v[j]
            for i in range(npd):
                pb = 0.0
                for j in range(nm):
                    pb += phi[i, j] * beta_v[j]
                r[i] = ped_m[i] * az[i] + ped_c[i] * bz[i] - ped_c[i] * pb
                kc = ped_k[i] + a1 * ped_c[i]
                h[i] = kc / d[i]
                s[i] = a0 * ped_m[i] / d[i]
                coef = ped_f[i, k1] + ped_c[i] * (pb - bz[i]) + h[i] * r[i]
                for j in range(nm):
                    g[i, j] = kc * phi[i, j] + ped_c[i] * ped_v[i, k1] * dphi[i, j]
                    rhs[j] += phi[i, j] * coef
            for j in range(nm):
                y[j] = rhs[j] * inv_kd[j]
            if npd > 0:
                for i in range(npd):
                    for j in range(nm):
                        w[i, j] = phi[i, j] * inv_kd[j]
                for i in range(npd):
                    gy = 0.0
                    for j in range(nm):
                        gy += g[i, j] * y[j]
                    sv[i] = s[i] * gy
                    for q in range(npd):
                        gw = 0.0
                        for j in range(nm):
                            gw += g[i, j] * w[q, j]
                        smat[i, q] = s[i] * gw + (1.0 if i == q else 0.0)
                _solve_small(smat, sv)
                for j in range(nm):
                    acc = y[j]
                    for q in range(npd):
                        acc -= w[q, j] * sv[q]
                    eta[j] = acc
            else:
                for j in range(nm):
                    eta[j] = y[j]
            for j in range(nm):
                etadd[j] = a0 * eta[j] - aeta[j]
                etad[j] = a1 * eta[j] - beta_v[j]
            for i in range(npd):
                gq = 0.0
                for j in range(nm):
                    gq += g[i, j] * eta[j]
                z[i] = (r[i] + gq) / d[i]
                zdd[i] = a0 * z[i] - az[i]
                zd[i] = a1 * z[i] - bz[i]
                u = 0.0
                ud = 0.0
                for j in range(nm):
                    u += phi[i, j] * eta[j]
                    ud += phi[i, j] * etad[j] + ped_v[i, k1] * dphi[i, j] * eta[j]
                fc[i] = ped_f[i, k1] + ped_k[i] * (z[i] - u) + ped_c[i] * (zd[i] - ud)
            iters = 1
        else:
            # uncoupled iterative scheme: predict the contact force from the last step
            for i in range(npd):
                fguess[i] = ped_f[i, k1] + (fc[i] - ped_f[i, n])
            iters = 0
            while True:
                iters += 1
                for j in range(nm):
                    rhs[j] = amb_modal[hold, j] + aeta[j] + cdiag[j] * beta_v[j]
                for i in range(npd):
                    for j in range(nm):
                        rhs[j] += phi[i, j] * fguess[i]
                for j in range(nm):
                    eta[j] = rhs[j] * inv_kd[j]
                    etad[j] = a1 * eta[j] - beta_v[j]
                err = 0.0
                fmax = 0.0
                for i in range(npd):
                    u = 0.0
                    ud = 0.0
                    for j in range(nm):
                        u += phi[i, j] * eta[j]
                        ud += phi[i, j] * etad[j] + ped_v[i, k1] * dphi[i, j] * eta[j]
                    z[i] = (
                        ped_m[i] * az[i] + ped_c[i] * bz[i] + ped_c[i] * ud + ped_k[i] * u
                    ) / d[i]
                    zd[i] = a1 * z[i] - bz[i]
                    fnew[i] = ped_f[i, k1] + ped_k[i] * (z[i] - u) + ped_c[i] * (zd[i] - ud)
                    e = abs(fnew[i] - fguess[i])
                    if e > err:
                        err = e
                    if abs(fnew[i]) > fmax:
                        fmax = abs(fnew[i])
                    fguess[i] = fnew[i]
                if err <= atol + rtol * fmax:
                    break
                if iters >= max_iter:
                    if failed < 0:
                        failed = k1
                    break
            for j in range(nm):
                etadd[j] = a0 * eta[j] - aeta[j]
            for i in range(npd):
                zdd[i] = a0 * z[i] - az[i]
                fc[i] = fnew[i]
        out_iters[n] = iters
        if fine_zdd.shape[1] > 0:
            for i in range(npd):
                fine_zdd[i, k1] = zdd[i]
            for q in range(station_phi.shape[0]):
                acc = 0.0
                for j in range(nm):
                    acc += station_phi[q, j] * etadd[j]
                fine_sacc[q, k1] = acc

        if k1 % substeps == 0:
            o = k1 // substeps
            for j in range(nm):
                out_eta[o, j] = eta[j]
                out_etad[o, j] = etad[j]
                out_etadd[o, j] = etadd[j]
            for i in range(npd):
                out_z[i, o] = z[i]
                out_zd[i, o] = zd[i]
                out_zdd[i, o] = zdd[i]
                out_fc[i, o] = fc[i] if ped_on[i, k1] else 0.0
    return failed
