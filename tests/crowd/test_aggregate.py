"""Consensus voting on synthetic peak lists (fast, exact expectations)."""

from __future__ import annotations

import time

import numpy as np
import pytest

from pedsense.crowd import CrowdPeaks, consensus, consensus_from_identifications
from pedsense.errors import InputError
from pedsense.signal import Identification, Peak


def synthetic_peaks(n_rec: int, modes=(3.59, 14.37), seed: int = 0, p_detect=0.8,
                    scatter=0.007, n_noise=4, pacing=True) -> CrowdPeaks:
    """Per recording: each mode seen with prob p_detect (scatter relative), pacing
    harmonics of a personal pace (labelled pacing for k=1,2, unlabelled k=3) and
    uniform noise peaks."""
    rng = np.random.default_rng(seed)
    rid, f, snr, unc, lab = [], [], [], [], []
    for r in range(n_rec):
        for m in modes:
            if rng.random() < p_detect:
                rid.append(r)
                f.append(m * (1 + scatter * rng.standard_normal()))
                snr.append(rng.uniform(5, 50))
                unc.append(0.003 * m)
                lab.append("mode")
        if pacing:
            fp = rng.uniform(1.6, 2.5)
            for k in (1, 2, 3):
                rid.append(r)
                f.append(k * fp)
                snr.append(100.0 / k)
                unc.append(0.01)
                lab.append("pacing" if k < 3 else "unknown")
        for _ in range(n_noise):
            rid.append(r)
            f.append(rng.uniform(1.0, 45.0))
            snr.append(rng.uniform(2, 8))
            unc.append(0.05)
            lab.append("unknown")
    return CrowdPeaks(np.array(rid), np.array(f), np.array(snr), np.array(unc),
                      np.array(lab), np.arange(n_rec))


def test_finds_the_bridge_modes_and_not_the_pacing():
    pk = synthetic_peaks(40)
    c = consensus(pk)
    f = np.array(c.frequencies_hz)
    assert list(f) == sorted(f)
    for m in (3.59, 14.37):
        mode = c.nearest(m, rel_tol=0.01)
        assert mode is not None, (m, f)
        assert abs(mode.frequency_hz / m - 1) < 0.004
        assert mode.ci_hz[0] <= mode.frequency_hz <= mode.ci_hz[1]
        assert mode.ci_hz[0] < m < mode.ci_hz[1]
        assert 20 <= mode.support <= 40
        assert len(mode.recording_ids) == mode.support
        assert mode.fraction == pytest.approx(mode.support / 40)
    # pacing (wandering) and noise do not make modes: only the two bridge modes
    assert len(c.modes) == 2, f


def test_one_vote_per_recording_per_cluster():
    pk = synthetic_peaks(10, modes=(5.0,), p_detect=1.0, pacing=False, n_noise=0)
    # every recording reports the mode twice (e.g. two ripples)
    twice = CrowdPeaks(np.r_[pk.recording_id, pk.recording_id],
                       np.r_[pk.frequency_hz, pk.frequency_hz * 1.001],
                       np.r_[pk.snr, pk.snr], np.r_[pk.uncertainty_hz, pk.uncertainty_hz],
                       np.r_[pk.label, pk.label], pk.recordings)
    m = consensus(twice).nearest(5.0, 0.01)
    assert m.support == 10
    assert sorted(m.recording_ids) == list(range(10))


def test_minimum_fraction_of_recordings():
    pk = synthetic_peaks(20, modes=(4.0, 9.0), p_detect=1.0, pacing=False, n_noise=0)
    # keep mode 9 Hz in only 4 of 20 recordings
    drop = (pk.frequency_hz > 8) & (pk.recording_id >= 4)
    pk = pk.select(~drop)
    assert consensus(pk, min_fraction=0.15).nearest(9.0, 0.01).support == 4
    assert consensus(pk, min_fraction=0.25).nearest(9.0, 0.01) is None
    assert consensus(pk, min_fraction=0.25).nearest(4.0, 0.01).support == 20


def test_robust_to_outliers_and_median_estimator():
    rng = np.random.default_rng(3)
    n = 30
    f = 6.0 * (1 + 0.003 * rng.standard_normal(n))
    f[:6] = 6.0 * 1.009  # a bunch of biased members inside the tolerance
    pk = CrowdPeaks(np.arange(n), f, np.full(n, 10.0), np.full(n, 0.02), np.full(n, "mode"),
                    np.arange(n))
    for est in ("median", "trimmed-mean"):
        m = consensus(pk, estimator=est, tolerance_rel=0.015).modes[0]
        assert abs(m.frequency_hz / 6.0 - 1) < 0.002, est
        assert m.spread_hz > 0


def test_empty_and_bad_arguments():
    empty = CrowdPeaks(np.array([], dtype=int), np.array([]), np.array([]), np.array([]),
                       np.array([], dtype=str), np.array([1, 2]))
    c = consensus(empty)
    assert c.modes == () and c.n_recordings == 2
    pk = synthetic_peaks(5)
    with pytest.raises(InputError):
        consensus(pk, min_fraction=1.5)
    with pytest.raises(InputError):
        consensus(pk, top_k=0)
    with pytest.raises(InputError):
        consensus(pk, estimator="mean")
    with pytest.raises(InputError):
        CrowdPeaks(np.array([7]), np.array([1.0]), np.array([1.0]), np.array([0.1]),
                   np.array(["mode"]), np.array([1]))


def test_from_identifications_uses_modes_and_skips_pacing():
    def ident(f1: float, fp: float) -> Identification:
        peaks = (Peak(fp, 1.0, 100.0, "pacing"), Peak(f1, 0.1, 20.0, "bridge", 0.01),
                 Peak(2 * fp, 0.5, 50.0, "pacing"))
        return Identification((f1,), fp, 1 / 22, peaks)

    rng = np.random.default_rng(0)
    ids = {i + 100: ident(3.6 * (1 + 0.004 * rng.standard_normal()), rng.uniform(1.6, 2.4))
           for i in range(12)}
    c = consensus_from_identifications(ids)
    assert len(c.modes) == 1
    assert abs(c.modes[0].frequency_hz / 3.6 - 1) < 0.005
    assert c.modes[0].support == 12
    assert set(c.modes[0].recording_ids) == set(ids)


def fast_synthetic(n_rec: int, seed: int = 1) -> CrowdPeaks:
    """Vectorised version of :func:`synthetic_peaks` (2 modes, 3 pacing, 9 noise per recording)."""
    rng = np.random.default_rng(seed)
    rid, f, snr, unc, lab = [], [], [], [], []
    for m in (3.59, 14.37):
        seen = np.flatnonzero(rng.random(n_rec) < 0.8)
        rid.append(seen)
        f.append(m * (1 + 0.007 * rng.standard_normal(seen.size)))
        snr.append(rng.uniform(5, 50, seen.size))
        unc.append(np.full(seen.size, 0.003 * m))
        lab.append(np.full(seen.size, "mode"))
    fp = rng.uniform(1.6, 2.5, n_rec)
    for k in (1, 2, 3):
        rid.append(np.arange(n_rec))
        f.append(k * fp)
        snr.append(np.full(n_rec, 100.0 / k))
        unc.append(np.full(n_rec, 0.01))
        lab.append(np.full(n_rec, "pacing" if k < 3 else "unknown"))
    rid.append(np.repeat(np.arange(n_rec), 9))
    f.append(rng.uniform(1.0, 45.0, 9 * n_rec))
    snr.append(rng.uniform(2, 8, 9 * n_rec))
    unc.append(np.full(9 * n_rec, 0.05))
    lab.append(np.full(9 * n_rec, "unknown"))
    r = np.concatenate(rid)
    o = np.argsort(r, kind="stable")
    return CrowdPeaks(r[o], np.concatenate(f)[o], np.concatenate(snr)[o],
                      np.concatenate(unc)[o], np.concatenate(lab)[o], np.arange(n_rec))


def test_100k_recordings_vote_in_seconds():
    pk = fast_synthetic(100_000)
    assert len(pk) > 1_300_000
    t = time.perf_counter()
    c = consensus(pk)
    dt = time.perf_counter() - t
    assert c.nearest(3.59, 0.005) is not None and c.nearest(14.37, 0.005) is not None
    assert c.nearest(3.59).support > 70_000
    assert len(c.modes) == 2, c.frequencies_hz
    # ~1 s on a quiet 2-core machine (benchmarks/bench_crowd.py); generous for shared CI
    assert dt < 10.0, dt


def _loaded_crowd(seed=0, n_walk=12, n_fixed=8, f1=4.0, f2=16.0, shift=-0.015):
    """Walkers (a pacing peak each) see f1 unbiased; fixed pedestrians see it lowered by ``shift``
    (their added mass); everyone sees f2 (above 9 Hz) unbiased."""
    rng = np.random.default_rng(seed)
    rid, f, snr, unc, lab = [], [], [], [], []
    for r in range(n_walk + n_fixed):
        walker = r < n_walk
        rows = [(f1 * (1 + (0.0 if walker else shift) + 0.002 * rng.standard_normal()), "mode"),
                (f2 * (1 + 0.002 * rng.standard_normal()), "mode")]
        if walker:
            rows.append((rng.uniform(1.6, 2.4), "pacing"))
        for fr, lb in rows:
            rid.append(r)
            f.append(fr)
            snr.append(20.0)
            unc.append(0.003 * fr)
            lab.append(lb)
    n = n_walk + n_fixed
    return CrowdPeaks(np.array(rid), np.array(f), np.array(snr), np.array(unc), np.array(lab),
                      np.arange(n))


@pytest.mark.parametrize("estimator", ["trimmed-mean", "median"])
def test_walkers_refine_low_modes_and_everyone_supports_them(estimator):
    pk = _loaded_crowd()
    c = consensus(pk, estimator=estimator)
    m1, m2 = c.nearest(4.0, rel_tol=0.03), c.nearest(16.0, rel_tol=0.03)
    assert m1.support == 20 and m2.support == 20
    assert abs(m1.frequency_hz / 4.0 - 1) < 0.002  # the walkers' value, not pulled 0.6 % low
    assert m1.ci_hz[0] < 4.0 < m1.ci_hz[1]
    assert abs(m2.frequency_hz / 16.0 - 1) < 0.002
    off = consensus(pk, estimator=estimator, prefer_walkers=False).nearest(4.0, rel_tol=0.03)
    assert off.frequency_hz < m1.frequency_hz - 0.002 * 4.0


def test_too_few_walkers_leave_the_mode_to_everyone():
    pk = _loaded_crowd(n_walk=2, n_fixed=18)
    m1 = consensus(pk).nearest(4.0, rel_tol=0.03)
    off = consensus(pk, prefer_walkers=False).nearest(4.0, rel_tol=0.03)
    unbounded = consensus(pk, fixed_bound=False).nearest(4.0, rel_tol=0.03)
    assert unbounded.frequency_hz == pytest.approx(off.frequency_hz)
    assert m1.frequency_hz >= unbounded.frequency_hz


def _bound_crowd(walker_shift, fixed, f0=4.0, n_walk=10, scatter=0.003):
    """Walkers at f0 (1 + walker_shift) +- scatter (u 0.6 %); ``fixed``: (relative shift, relative u)."""
    rng = np.random.default_rng(3)
    rows = []
    for r in range(n_walk):
        rows += [(r, f0 * (1 + walker_shift + scatter * rng.standard_normal()), 0.006, "mode"),
                 (r, rng.uniform(1.6, 2.4), 0.01, "pacing")]
    for j, (sh, u) in enumerate(fixed):
        rows.append((n_walk + j, f0 * (1 + sh), u, "mode"))
    rid, f, u, lab = (np.array(c) for c in zip(*rows, strict=True))
    return CrowdPeaks(rid, f, np.full(rid.size, 20.0), u * f, lab, np.arange(n_walk + len(fixed)))


def test_a_precise_fixed_pedestrian_bounds_a_low_mode_from_below():
    # walkers' mean 0.3 % low (noise); a jumper's sharp peak 0.05 % low (light, near a support)
    # and a standing person's 1.2 % low (heavy, midspan): mass can only lower the mode, so the
    # highest precise fixed estimate is a lower bound of the empty-bridge value
    pk = _bound_crowd(-0.003, [(-0.0005, 0.0025), (-0.012, 0.003)])
    m = consensus(pk).nearest(4.0, rel_tol=0.03)
    free = consensus(pk, fixed_bound=False).nearest(4.0, rel_tol=0.03)
    assert free.frequency_hz < 4.0 * (1 - 0.002)
    assert m.frequency_hz == pytest.approx(4.0 * (1 - 0.0005))
    assert m.ci_hz[0] <= m.frequency_hz <= m.ci_hz[1]


def test_the_fixed_bound_ignores_imprecise_inconsistent_and_high_modes():
    free = consensus(_bound_crowd(-0.003, [])).nearest(4.0, rel_tol=0.03).frequency_hz
    # imprecise (u 0.8 %): not a bound
    pk = _bound_crowd(-0.003, [(0.0, 0.008)])
    assert consensus(pk).nearest(4.0, rel_tol=0.03).frequency_hz == pytest.approx(free, rel=2e-4)
    # 2 % above ten walkers (many standard errors): an outlier, not a bound
    pk = _bound_crowd(-0.003, [(0.017, 0.002)])
    assert consensus(pk).nearest(4.0, rel_tol=0.03).frequency_hz < 4.0
    # walkers scattering 1.3 % while claiming 0.6 %: their uncertainties (and the bound's) are
    # not believable, so no bound
    pk = _bound_crowd(-0.003, [(0.0, 0.0025)], scatter=0.013)
    on = consensus(pk).nearest(4.0, rel_tol=0.03).frequency_hz
    assert on == pytest.approx(consensus(pk, fixed_bound=False).nearest(4.0, rel_tol=0.03).frequency_hz)
    assert consensus(_bound_crowd(-0.003, [(0.0, 0.0025)], scatter=0.004)).nearest(
        4.0, rel_tol=0.03).frequency_hz == pytest.approx(4.0)
    # above 9 Hz everyone refines the mode and no bound applies
    pk = _bound_crowd(-0.003, [(-0.0005, 0.0025)], f0=12.0)
    on = consensus(pk).nearest(12.0, rel_tol=0.03).frequency_hz
    assert on == pytest.approx(consensus(pk, fixed_bound=False).nearest(12.0, rel_tol=0.03).frequency_hz)


def test_a_dense_core_survives_a_window_widened_over_ripples():
    """Crowd trial 44 of seed 0 (20 simulated crossings, f_b1 6.744 Hz at 0.9 % damping):
    15 recordings' modes lie at 6.63-6.80 Hz among ~20 weak ripples at 6.4-7.0 Hz. The
    adaptive window widened over the ripples and recentred off the dense core, which then
    failed the concentration test at the drifted centre: no consensus mode within 3 % of
    f_b1 at all. Concentration is now tested anywhere in the window."""
    from pedsense.crowd.validate import run_trial

    t = run_trial(0, 44, 20)
    assert t.f1_estimate_hz is not None, t.consensus_hz
    assert t.f1_support >= 10
    assert abs(t.f1_error_pct) < 1.0
