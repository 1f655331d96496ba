"""Consensus voting on synthetic peak lists (fast, exact expectations)."""

from __future__ import annotations

import re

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


@pytest.mark.parametrize("label, votes", [("unknown", True), ("", True), ("mode", True),
                                          ("harmonic", False), ("pacing", False),
                                          ("hump", False), ("pedestrian", False)])
def test_only_mode_and_unclassified_labels_vote(label, votes):
    """A peak at 7 Hz in all 40 recordings, called a bridge mode in 20 of them and ``label`` in
    the others: the others support the mode only when their label may vote (a label pedsense
    does not know, another tool's "harmonic", voted as a bridge candidate)."""
    pk = synthetic_peaks(40)
    extra = np.arange(40)
    labels = np.where(extra < 20, "bridge", label)
    pk = CrowdPeaks(np.r_[pk.recording_id, extra],
                    np.r_[pk.frequency_hz, 7.0 * (1 + 0.001 * np.sin(extra))],
                    np.r_[pk.snr, np.full(40, 30.0)], np.r_[pk.uncertainty_hz, np.full(40, 0.01)],
                    np.r_[pk.label, labels], np.arange(40))
    mode = consensus(pk).nearest(7.0, rel_tol=0.01)
    assert mode is not None
    assert mode.support == (40 if votes else 20)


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
    # symmetric synthetic errors, no pedestrians' added mass: the trimmed mean
    sym = {"estimator": "trimmed-mean"}
    assert consensus(pk, min_fraction=0.15, **sym).nearest(9.0, 0.01).support == 4
    assert consensus(pk, min_fraction=0.25, **sym).nearest(9.0, 0.01) is None
    assert consensus(pk, min_fraction=0.25, **sym).nearest(4.0, 0.01).support == 20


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
    with pytest.raises(InputError, match=r"min_fraction must be in \[0, 1\], got 1.5"):
        consensus(pk, min_fraction=1.5)
    with pytest.raises(InputError, match="top_k must be at least 1, got 0"):
        consensus(pk, top_k=0)
    with pytest.raises(InputError, match="estimator must be one of .*got 'mean'"):
        consensus(pk, estimator="mean")
    with pytest.raises(InputError, match="some peaks belong to recordings not in `recordings`"):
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


def test_100k_recordings_vote_the_right_modes():
    """Scale, not speed (the time is measured by benchmarks/bench_crowd.py)."""
    pk = fast_synthetic(100_000)
    assert len(pk) > 1_300_000
    c = consensus(pk)
    # each mode is seen by 80 % of the recordings, 0.7 % scatter; the unlabelled noise peaks
    # (9 per recording over 1-45 Hz) that fall inside a cluster's window vote too (measured:
    # 80 478 and 82 423). Every recording has a gait comb, so all are walkers, read as
    # lowered by the walking body's expected shift (walker_shift_rel, checked against the
    # body's dynamic mass below): 0.13 % at 3.59 Hz
    from pedsense.crowd.onesided import walker_shift_rel

    for f in (3.59, 14.37):
        m = c.nearest(f, 0.005)
        assert m is not None and 79_500 < m.support < 84_000, (f, m)
        beta = walker_shift_rel(m.frequency_hz)
        assert m.frequency_hz * (1 - beta) == pytest.approx(f, rel=2e-4), (f, m.frequency_hz)
    assert len(c.modes) == 2, c.frequencies_hz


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
    sym = {"estimator": "trimmed-mean"}
    m1 = consensus(pk).nearest(4.0, rel_tol=0.03)
    off = consensus(pk, prefer_walkers=False, **sym).nearest(4.0, rel_tol=0.03)
    two = consensus(pk, **sym).nearest(4.0, rel_tol=0.03)
    assert two.frequency_hz == pytest.approx(off.frequency_hz)
    # the one-sided likelihood reads the 18 fixed pedestrians as lowered
    assert m1.frequency_hz > two.frequency_hz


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


def _rel(pk, f0=4.0, **kw):
    return consensus(pk, **kw).nearest(f0, rel_tol=0.03).frequency_hz / f0 - 1.0


def test_a_precise_fixed_pedestrian_bounds_a_low_mode_from_below():
    # walkers' mean 0.3 % low (noise); a jumper's sharp peak 0.05 % low (light, near a support)
    # and a standing person's 1.2 % low (heavy, midspan): mass can only lower the mode, so a
    # precise fixed estimate is a (soft) lower bound of the empty-bridge value
    pk = _bound_crowd(-0.003, [(-0.0005, 0.0025), (-0.012, 0.003)])
    m = consensus(pk).nearest(4.0, rel_tol=0.03)
    free = _rel(pk, estimator="trimmed-mean")
    assert free < -0.002
    # pulled up towards the jumper's value by as much as its stated uncertainty (0.32 % with
    # the 0.2 % floor) allows against ten walkers (standard error 0.2 %)
    assert free + 0.0005 < m.frequency_hz / 4.0 - 1 < 0.0
    assert m.ci_hz[0] <= 4.0 <= m.ci_hz[1]
    # a sharper jump (u 0.1 %, floor 0.05 %) bounds harder
    sharp = consensus(_bound_crowd(-0.003, [(-0.0005, 0.001), (-0.012, 0.003)]),
                      uncertainty_floor_rel=0.0005).nearest(4.0, rel_tol=0.03)
    assert -0.0015 < sharp.frequency_hz / 4.0 - 1 < 0.0
    # the heavy standing person 1.2 % low says little: a lower bound far below
    assert _rel(_bound_crowd(-0.003, [(-0.012, 0.003)])) == pytest.approx(
        _rel(_bound_crowd(-0.003, [])), abs=0.0005)


def test_the_one_sided_likelihood_resists_outliers_and_imprecise_bounds():
    walkers_only = _rel(_bound_crowd(-0.003, []))
    assert walkers_only == pytest.approx(_rel(_bound_crowd(-0.003, []), estimator="trimmed-mean"),
                                         abs=0.001)
    # imprecise (u 0.8 %) at the true value: a weak bound, a small pull
    assert _rel(_bound_crowd(-0.003, [(0.0, 0.008)])) - walkers_only < 0.001
    # 1.7 % above ten walkers (many standard errors): an outlier, not a bound
    assert _rel(_bound_crowd(-0.003, [(0.017, 0.002)])) < 0.0
    # above 9 Hz a standing body weighs in at a fraction of its mass (0.26 M at 12 Hz):
    # a fixed estimate 1 % below the walkers is then evidence against them, not a loose bound
    low = _rel(_bound_crowd(0.0, [(-0.01, 0.002)] * 5, f0=4.0), f0=4.0)
    high = _rel(_bound_crowd(0.0, [(-0.01, 0.002)] * 5, f0=12.0), f0=12.0)
    assert high < low


def test_the_shift_scale_follows_the_standing_body_dynamic_mass():
    from pedsense.crowd.onesided import fixed_shift_scale_rel

    assert fixed_shift_scale_rel(3.0) == pytest.approx(0.01, rel=0.15)
    assert fixed_shift_scale_rel(9.0) == pytest.approx(0.01 * 0.493 / 1.1, rel=0.02)
    assert fixed_shift_scale_rel(15.0) < 0.002
    assert fixed_shift_scale_rel(200.0) == pytest.approx(0.01 * 0.02)


def test_a_crowd_without_walkers_is_read_as_lowered():
    """Everyone standing or jumping: each estimate is the loaded bridge's, so the mode lies
    above their trimmed mean by about the mean shift (1 % at 4 Hz)."""
    rng = np.random.default_rng(5)
    f0 = 4.0
    shifts = rng.exponential(0.01, 40)
    f = f0 * (1 - shifts) * (1 + 0.002 * rng.standard_normal(40))
    pk = CrowdPeaks(np.arange(40), f, np.full(40, 20.0), 0.002 * f, np.full(40, "mode"),
                    np.arange(40))
    one = _rel(pk)
    sym = _rel(pk, estimator="trimmed-mean")
    assert sym < -0.005
    assert abs(one) < 0.004 < abs(sym)


def _standing_beside_walkers(n=30, f0=4.0, seed=5):
    """Everyone stands (lowered by their mass, exponential 1 % at 4 Hz) while somebody else
    walks past, so every recording also holds that walker's gait comb."""
    rng = np.random.default_rng(seed)
    f = f0 * (1 - rng.exponential(0.01, n)) * (1 + 0.002 * rng.standard_normal(n))
    rid = np.r_[np.arange(n), np.arange(n)]
    freq = np.r_[f, rng.uniform(1.7, 2.2, n)]
    lab = np.r_[np.full(n, "mode"), np.full(n, "pacing")]
    return rid, freq, lab


def test_a_declared_activity_overrides_the_gait_comb():
    rid, f, lab = _standing_beside_walkers()
    n = 30
    args = (rid, f, np.full(rid.size, 20.0), 0.002 * f, lab, np.arange(n))
    comb = CrowdPeaks(*args)
    declared = CrowdPeaks(*args, recording_activity=np.full(n, "Standing"))
    assert comb.walker_recordings().size == n and declared.walker_recordings().size == 0
    # read as walkers (unbiased), the standing crowd's mode is their mean, ~1 % low; declared
    # standing, their values are soft lower bounds and the mode comes back up
    assert _rel(comb) < -0.006
    assert abs(_rel(declared)) < 0.004
    # a declared walker without a detected comb is still a walker; unknown leaves the comb
    act = np.array(["walking", "unknown", "jumping"] + ["standing"] * (n - 3))
    mixed = CrowdPeaks(*args, recording_activity=act)
    assert mixed.walker_recordings().tolist() == [0, 1]
    sub = mixed.restrict(np.array([2, 1, 99]))  # ids 1, 2, 99 (not in the set: unknown)
    assert sub.recording_activity.tolist() == ["unknown", "jumping", "unknown"]
    with pytest.raises(InputError, match="one entry per recording"):
        CrowdPeaks(*args, recording_activity=np.full(n - 1, "walking"))
    assert mixed.restrict(np.int64(1)).recording_activity.tolist() == ["unknown"]
    padded = CrowdPeaks(*args, recording_activity=np.array([" Walking "] + ["standing"] * (n - 1)))
    assert padded.walker_recordings().tolist() == [0]


def test_from_identifications_takes_declared_activities():
    def ident(f):
        return Identification(bridge_frequencies_hz=(f,), pacing_hz=1.9, resolution_hz=0.04,
                              peaks=(Peak(f, 1.0, 20.0, "bridge", 0.01),
                                     Peak(1.9, 2.0, 30.0, "pacing", 0.01)))

    ids = {10: ident(4.0), 11: ident(3.96), 12: ident(3.97)}
    pk = CrowdPeaks.from_identifications(ids, {10: "walking", 12: "standing"})
    assert pk.recording_activity.tolist() == ["walking", "unknown", "standing"]
    assert pk.walker_recordings().tolist() == [10, 11]
    with pytest.raises(InputError, match="2 activities for 3"):
        CrowdPeaks.from_identifications(list(ids.values()), ["walking", None])
    c = consensus_from_identifications(list(ids.values()), ["standing"] * 3)
    assert c.nearest(4.0, rel_tol=0.03).support == 3


def test_the_profile_interval_narrows_with_more_walkers():
    def width(n):
        m = consensus(_bound_crowd(0.0, [], n_walk=n)).nearest(4.0, rel_tol=0.03)
        assert m.ci_hz[0] < m.frequency_hz < m.ci_hz[1]
        return m.ci_hz[1] - m.ci_hz[0]

    assert width(40) < 0.7 * width(10)


def test_a_dense_core_survives_a_window_widened_over_ripples():
    """Crowd trial 44 of seed 0 (20 simulated crossings, f_b1 6.744 Hz at 0.9 % damping):
    15 recordings' modes lie at 6.63-6.80 Hz among ~20 weak ripples at 6.4-7.0 Hz. The
    adaptive window widened over the ripples and recentred off the dense core, which then
    failed the concentration test at the drifted centre: no consensus mode within 3 % of
    f_b1 at all. Concentration is now tested anywhere in the window."""
    from pedsense.crowd.validate import run_trial

    t = run_trial(0, 44, 20)
    assert t.f1_estimate_hz is not None, t.consensus_hz
    # the consensus's f_b1 is its lowest mode, what a blind reader would take
    assert t.f1_estimate_hz == min(t.consensus_hz)
    assert t.f1_nearest_hz == min(t.consensus_hz, key=lambda f: abs(np.log(f / t.f1_hz)))
    assert t.f1_support >= 10
    assert abs(t.f1_error_pct) < 1.0


def test_unclassified_peaks_alone_do_not_make_a_mode():
    """Weak unknown peaks that line up by chance (no recording called them a mode) are noise;
    the same cluster with a few identified modes in it is a mode."""
    rng = np.random.default_rng(2)
    n = 20
    f = 40.0 * (1 + 0.004 * rng.standard_normal(n))
    unknown = CrowdPeaks(np.arange(n), f, np.full(n, 3.0), 0.004 * f, np.full(n, "unknown"),
                         np.arange(n))
    assert consensus(unknown).nearest(40.0, 0.02) is None
    assert consensus(unknown, min_mode_fraction=0.0).nearest(40.0, 0.02).support == n
    lab = np.full(n, "unknown")
    lab[:3] = "mode"
    some = CrowdPeaks(np.arange(n), f, np.full(n, 3.0), 0.004 * f, lab, np.arange(n))
    assert consensus(some).nearest(40.0, 0.02).support == n


def test_the_profile_interval_holds_on_both_sides_in_a_large_crowd():
    """The interval edges are searched on their own side of the maximum (a 1000-recording
    crowd once got a lower edge equal to the estimate), and a lone fixed estimate's upper
    edge reaches over its shift scale (1 % at low frequency), not just its own sigma."""
    from pedsense.crowd.onesided import one_sided_ml

    rng = np.random.default_rng(1)
    f = np.r_[5.0 * (1 + 0.002 * rng.standard_normal(200)), 5.05, 4.9]
    mu, lo, hi = one_sided_ml(f, np.full(f.size, 0.002), np.ones(f.size, bool))
    assert lo < mu - 0.0005 and hi > mu + 0.0005
    assert hi - mu == pytest.approx(mu - lo, rel=0.3)  # walkers only: nearly symmetric
    mu, lo, hi = one_sided_ml(np.array([2.0]), np.array([0.002]), np.array([False]))
    assert lo < 2.0 < mu < hi and hi > 2.03
    with pytest.raises(InputError, match="needs finite positive frequencies and uncertainties"):
        one_sided_ml(np.array([2.0]), np.array([np.nan]), np.array([False]))


def test_walkers_are_read_lowered_by_the_walking_bodys_expected_shift():
    """The walking body (paper Eq. 3, 75 kg at 1.8 Hz) resonates near 2.6 Hz, so a walker's
    added mass matters below ~4 Hz and fades above: walkers who all read f0 (1 - beta(f0))
    give back f0; with the shift switched off, their mean."""
    from pedsense.crowd.onesided import walker_shift_rel
    from pedsense.signal.added_mass import dynamic_mass_kg, walking_pedestrian

    m, c, k = walking_pedestrian(75.0, 1.8)  # m = 50.1 kg: the model's moving mass
    assert dynamic_mass_kg(2.5, m, c, k).real / m == pytest.approx(1.08, abs=0.01)
    assert walker_shift_rel(2.5) == pytest.approx(0.003 * 1.08 / 1.1, rel=0.02)
    assert walker_shift_rel(4.0) < 0.001 and walker_shift_rel(15.0) < 0.0001
    assert walker_shift_rel(2.5, 0.0) == 0.0
    for f0 in (2.5, 6.0):
        beta = walker_shift_rel(f0)
        pk = _bound_crowd(-beta, [], f0=f0, n_walk=40, scatter=0.0005)
        assert _rel(pk, f0=f0) == pytest.approx(0.0, abs=0.0003)
        assert _rel(pk, f0=f0, walker_shift_scale_rel=0.0) == pytest.approx(-beta, abs=0.0003)
    with pytest.raises(InputError, match="walker_shift_scale_rel"):
        consensus(_bound_crowd(0.0, []), walker_shift_scale_rel=-0.01)
    # a large (non-default) shift still lies inside the search: walkers all at f0 (1 - beta)
    big = walker_shift_rel(2.0, 0.0999)
    assert big > 0.1
    pk = _bound_crowd(-big, [], f0=2.0, n_walk=6, scatter=0.0005)
    m = consensus(pk, walker_shift_scale_rel=0.0999).nearest(2.0, rel_tol=0.03)
    assert m.frequency_hz == pytest.approx(2.0, rel=0.002)
    assert m.ci_hz[0] < 2.0 < m.ci_hz[1]


def test_deck_sensors_are_read_unbiased():
    """A sensor lying on the deck carries no body: the one-sided likelihood reads it with no
    shift at all (walkers: mu (1 - beta); fixed pedestrians: a soft lower bound). The same
    estimates declared walking come out higher by the walker's beta, declared standing higher
    still; a deck record that holds a passer-by's gait comb is not a walker."""
    from pedsense.crowd.onesided import one_sided_ml, walker_shift_rel

    f0 = 2.5
    beta = walker_shift_rel(f0)
    rid, f, lab = _standing_beside_walkers(n=30, f0=f0)
    n = 30
    f[:n] = f0 * (1 + 0.001 * np.random.default_rng(8).standard_normal(n))
    args = (rid, f, np.full(rid.size, 20.0), 0.002 * f, lab, np.arange(n))
    rel = {act: _rel(CrowdPeaks(*args, recording_activity=np.full(n, act)), f0=f0)
           for act in ("deck", "walking", "standing")}
    mean = float(np.mean(f[:n])) / f0 - 1.0
    assert rel["deck"] == pytest.approx(mean, abs=0.0003)
    assert rel["walking"] - rel["deck"] == pytest.approx(beta / (1 - beta), abs=0.0003)
    assert rel["standing"] > rel["walking"] + 0.0005  # soft lower bounds: mu above them all
    deck = CrowdPeaks(*args, recording_activity=np.array(["deck", "walking"] + ["unknown"] * (n - 2)))
    assert deck.unloaded_recordings().tolist() == [0]
    assert 0 not in deck.walker_recordings() and 1 in deck.walker_recordings()
    assert CrowdPeaks(*args).unloaded_recordings().size == 0
    # the trimmed mean's walker preference counts deck sensors with the walkers
    fv = np.r_[f0 * np.ones(4), f0 * (1 - 0.004) * np.ones(6)]
    pk = CrowdPeaks(np.arange(10), fv, np.full(10, 20.0), 0.002 * fv, np.full(10, "mode"),
                    np.arange(10), recording_activity=np.array(["deck"] * 4 + ["standing"] * 6))
    assert _rel(pk, f0=f0, estimator="trimmed-mean") == pytest.approx(0.0, abs=1e-9)
    assert _rel(pk, f0=f0, estimator="trimmed-mean", prefer_walkers=False) < -0.001
    # one_sided_ml directly: unloaded wins over a walker flag
    mu, lo, hi = one_sided_ml(np.full(5, f0), np.full(5, 0.002), np.ones(5, bool),
                              unloaded=np.ones(5, bool))
    assert mu == pytest.approx(f0, rel=1e-6) and lo < f0 < hi
    with pytest.raises(InputError, match="unloaded"):
        one_sided_ml(np.full(5, f0), np.full(5, 0.002), np.ones(5, bool), unloaded=np.ones(4, bool))


def test_walkers_and_deck_sensors_mix_in_one_mode():
    """Each symmetric member carries its own expected shift: walkers beta, deck sensors none.
    Half walkers reading f0 (1 - beta) and half deck sensors reading f0 give back f0, also
    when the members span several evaluation chunks; two deck sensors among many standing
    people keep their stated uncertainty (the crowd's spread is the standing people's
    added mass) and pull the mode to themselves."""
    from pedsense.crowd import onesided
    from pedsense.crowd.onesided import one_sided_ml, walker_shift_rel

    f0 = 2.5
    beta = walker_shift_rel(f0)
    for n in (20, onesided._CHUNK + 7):
        walk = np.arange(n) % 2 == 0
        f = np.where(walk, f0 * (1 - beta), f0)
        mu, lo, hi = one_sided_ml(f, np.full(n, 0.002), walk, unloaded=~walk)
        assert mu == pytest.approx(f0, rel=2e-5) and lo < f0 < hi
    rng = np.random.default_rng(4)
    standing = f0 * (1 - rng.exponential(0.01, 20))
    f = np.r_[f0, f0, standing]
    deck = np.r_[True, True, np.zeros(20, bool)]
    mu, _, _ = one_sided_ml(f, np.full(f.size, 0.002), np.zeros(f.size, bool), unloaded=deck)
    # measured -0.05 %; with the crowd's spread inflating the deck sensors too, -0.24 %
    assert mu == pytest.approx(f0, rel=0.001)


def _split_crowd(walkers_see_lower: bool, n_walk=10, n_fixed=8, f0=4.0, low=0.96):
    """Walkers' modes at f0; fixed pedestrians' records hold f0 and a coupled split at low * f0."""
    rng = np.random.default_rng(5)
    rows = []
    for r in range(n_walk):
        rows += [(r, f0 * (1 + 0.002 * rng.standard_normal()), 0.003, "mode"),
                 (r, rng.uniform(1.6, 2.4), 0.01, "pacing")]
        if walkers_see_lower:
            rows.append((r, low * f0 * (1 + 0.002 * rng.standard_normal()), 0.003, "mode"))
    for j in range(n_fixed):
        rows += [(n_walk + j, f0 * (1 - 0.004 + 0.002 * rng.standard_normal()), 0.003, "mode"),
                 (n_walk + j, low * f0 * (1 + 0.003 * rng.standard_normal()), 0.003, "mode")]
    rid, f, u, lab = (np.array(c) for c in zip(*rows, strict=True))
    return CrowdPeaks(rid, f, np.full(rid.size, 20.0), u * f, lab, np.arange(n_walk + n_fixed))


def test_a_split_only_fixed_pedestrians_see_is_not_a_bridge_mode():
    """Crowd trial 20 of seed 0: a 6.56 Hz bridge, near the standing body's 5.7 Hz, and the
    people standing or jumping on it show a second coupled mode 2 % below f_b1; no walker
    identified it. The consensus's lowest mode was that split (a miss), now it is f_b1."""
    pk = _split_crowd(walkers_see_lower=False)
    freqs = consensus(pk).frequencies_hz
    assert abs(freqs[0] / 4.0 - 1) < 0.005, freqs
    off = consensus(pk, split_gap_rel=0.0, split_walker_ratio=0.0).frequencies_hz
    assert abs(off[0] / 3.84 - 1) < 0.005, off
    # a close pair that the walkers see too is two bridge modes: both stay
    both = consensus(_split_crowd(walkers_see_lower=True)).frequencies_hz
    assert abs(both[0] / 3.84 - 1) < 0.005 and abs(both[1] / 4.0 - 1) < 0.005, both
    with pytest.raises(InputError, match=r"split_gap_rel and split_walker_ratio must be in \[0, 1\)"):
        consensus(pk, split_gap_rel=1.5)
    assert len(consensus(pk, split_gap_rel=0.0).frequencies_hz) == len(off)


def test_deck_sensors_vouch_for_a_close_lower_mode_and_chains_are_judged_on_kept_modes():
    # ten walkers see 4.0 Hz only, ten deck sensors (no body) see 3.84 and 4.0 Hz: the lower
    # mode is the bridge's, not a body's split
    rows = []
    for r in range(10):
        rows += [(r, 4.0 * (1 + 0.001 * (r - 5)), "mode"), (r, 1.8 + 0.05 * r, "pacing")]
    for r in range(10, 20):
        rows += [(r, 4.0 * (1 + 0.001 * (r - 15)), "mode"), (r, 3.84 * (1 + 0.001 * (r - 15)), "mode")]
    rid, f, lab = (np.array(c) for c in zip(*rows, strict=True))
    act = np.array(["walking"] * 10 + ["deck"] * 10)
    pk = CrowdPeaks(rid, f, np.full(rid.size, 20.0), 0.003 * f, lab, np.arange(20),
                    recording_activity=act)
    freqs = consensus(pk).frequencies_hz
    assert len(freqs) == 2 and abs(freqs[0] / 3.84 - 1) < 0.003, freqs
    # modes at 3.91, 4.06 and 4.20 Hz identified by 0, 3 and 12 walkers: 4.06 Hz is dropped
    # against 4.20 Hz, and 3.91 Hz is then judged against 4.20 Hz (7 % away): it stays
    rng = np.random.default_rng(0)

    def jit(f):
        return f * (1 + 0.001 * rng.standard_normal())

    rows = []
    for r in range(12):
        rows += [(r, jit(4.20), "mode"), (r, 1.7 + 0.05 * r, "pacing")]
        if r < 3:
            rows.append((r, jit(4.06), "mode"))
    for r in range(12, 20):
        rows += [(r, jit(3.91), "mode"), (r, jit(4.06), "mode")]
    rid, f, lab = (np.array(c) for c in zip(*rows, strict=True))
    pk = CrowdPeaks(rid, f, np.full(rid.size, 20.0), 0.003 * f, lab, np.arange(20))
    freqs = consensus(pk, estimator="median").frequencies_hz
    assert [round(x, 1) for x in freqs] == [3.9, 4.2], freqs


def test_crowd_trial_20_reads_f_b1_not_the_standing_peoples_split():
    """The simulated case behind the rule above (seed 0, trial 20, 20 crossings): its lowest
    consensus mode was 2.2 % below f_b1 (9 members: 7 standing or jumping, 2 walkers' weak
    unclassified peaks)."""
    from pedsense.crowd.validate import run_trial

    t = run_trial(0, 20, 20)
    assert t.f1_hit, (t.f1_error_pct, t.consensus_hz)
    assert sum(abs(f / t.f1_hz - 1) <= 0.03 for f in t.consensus_hz) == 1, t.consensus_hz


def _spurious_and_missed(crowd, n_crowds, modes=(4.0, 16.0), **vote):
    """Over ``n_crowds`` crowds ``crowd(seed)``: consensus modes more than 3 % from every true
    mode, and true modes with no consensus mode within 1 %."""
    spurious = missed = 0
    for seed in range(n_crowds):
        c = consensus(crowd(seed), **vote)
        spurious += sum(min(abs(f / m - 1) for m in modes) > 0.03 for f in c.frequencies_hz)
        missed += sum(c.nearest(m, rel_tol=0.01) is None for m in modes)
    return spurious, missed


def test_chance_coincidences_of_weak_modes_do_not_become_consensus_modes():
    """Every record also calls six uniform noise peaks "modes" (a low bridge threshold):
    the relative vote window at 10-45 Hz collects chance coincidences of them; the
    coincidence test keeps only weak clusters that beat the candidates' local density.
    The true modes are weak here too (9.5 dB), so they are tested as well and must stay."""
    def noisy_modes(seed):
        pk = synthetic_peaks(20, modes=(4.0, 16.0), seed=seed, p_detect=0.6, n_noise=6)
        lab = pk.label.copy()
        noise = (lab == "unknown") & (pk.uncertainty_hz == 0.05)
        lab[noise] = "mode"
        snr = np.where(lab == "mode", 3.0, pk.snr)  # 9.5 dB: below a single record's 12 dB
        return CrowdPeaks(pk.recording_id, pk.frequency_hz, snr, pk.uncertainty_hz, lab,
                          pk.recordings)

    def spurious_and_missed(alpha):
        return _spurious_and_missed(noisy_modes, 20, coincidence_alpha=alpha)

    # measured: 76 spurious modes over the 20 crowds without the test, 5 with it
    assert spurious_and_missed(None)[0] >= 40
    spurious, missed = spurious_and_missed(0.3)
    assert spurious <= 10 and missed == 0


def test_coincidence_test_closed_form():
    """Uniform background of 200 candidates per log unit: a 2 tol = 0.02 window expects 4 by
    chance; over 50 windows, 12 votes pass at alpha 0.3 (P = 1.1e-3) and 9 do not (0.021)."""
    from pedsense.crowd.aggregate import _beats_coincidence

    x = np.sort(np.r_[np.linspace(0.0, 1.0, 201), np.full(12, 0.5), np.full(9, 0.25)])
    ok = _beats_coincidence(x, np.array([0.5, 0.25]), np.array([0.01, 0.01]),
                            np.array([12, 9]), 0.01, 0.3, 0.2)
    assert ok.tolist() == [True, False]
    # a cluster at the edge of the candidates' range sees the density of its one side
    edge = _beats_coincidence(x, np.array([0.0]), np.array([0.01]), np.array([12]), 0.01,
                              0.3, 0.2)
    assert edge.tolist() == [True]


@pytest.mark.parametrize("kw, says", [
    ({"coincidence_alpha": 0.0}, "coincidence_alpha must be positive or None, got 0.0"),
    ({"coincidence_alpha": -1.0}, "coincidence_alpha must be positive or None, got -1.0"),
    ({"coincidence_alpha_modes": 0.0}, "coincidence_alpha_modes must be positive or None, got 0.0"),
    ({"coincidence_background_rel": 0.0}, "coincidence_background_rel must lie between"),
    ({"strong_mode_snr_db": float("nan")}, "strong_mode_snr_db must be finite, got 0.2 and nan"),
])
def test_coincidence_settings_are_checked(kw, says):
    with pytest.raises(InputError, match=re.escape(says)):
        consensus(synthetic_peaks(10), **kw)


def _physical_crowd(rng, modal_mass_kg, f0=3.0, n_fixed=8, n_walk=12):
    """Members of one mode as the paper's body models move them on a bridge of known modal
    mass: fixed pedestrians (45-100 kg at 15-42 % of the span, the standing body of Eq. 1)
    read f0 / sqrt(1 + m phi^2 Re m_dyn / (m M)), with 0.25 % measurement error; walkers
    (75 kg at 1.6-2.5 Hz pacing, the walking body of Eq. 3, phi^2 3/4 over a crossing) with
    0.6 %. Independent of the module under test: the shifts are computed here from
    ``pedsense.signal.added_mass``."""
    from pedsense.signal.added_mass import dynamic_mass_kg, standing_pedestrian, walking_pedestrian

    f, s, w = [], [], []
    for _ in range(n_fixed):
        mass, x = rng.uniform(45, 100), rng.uniform(0.15, 0.42)
        md = dynamic_mass_kg(f0, *standing_pedestrian(mass)).real
        fc = f0 / np.sqrt(1 + np.sin(np.pi * x) ** 2 * md / modal_mass_kg)
        f.append(fc * (1 + 0.0025 * rng.standard_normal()))
        s.append(0.0025)
        w.append(False)
    for _ in range(n_walk):
        md = dynamic_mass_kg(f0, *walking_pedestrian(75.0, rng.uniform(1.6, 2.5))).real
        fc = f0 / np.sqrt(1 + 0.75 * md / modal_mass_kg)
        f.append(fc * (1 + 0.006 * rng.standard_normal()))
        s.append(0.006)
        w.append(True)
    return np.array(f), np.array(s), np.array(w)


def test_a_known_modal_mass_removes_the_added_mass_bias_of_a_light_bridge():
    """On light bridges (modal mass 1.5-3 t: a 75 kg person at midspan lowers a 3 Hz mode by
    ~1.5-3 %), the blind likelihood's population scale under-corrects; told the modal mass,
    the likelihood is unbiased and its 95 % interval covers the empty-bridge value."""
    from pedsense.crowd.onesided import one_sided_ml

    rng = np.random.default_rng(11)
    blind, known, covered, z = [], [], [], []
    for _ in range(120):
        mm = rng.uniform(1500.0, 3000.0)
        f, s, w = _physical_crowd(rng, mm)
        blind.append(one_sided_ml(f, s, w)[0] / 3.0 - 1)
        mu, lo, hi = one_sided_ml(f, s, w, modal_mass_kg=mm)
        known.append(mu / 3.0 - 1)
        covered.append(lo <= 3.0 <= hi)
        z.append((mu - 3.0) / ((hi - lo) / (2 * 1.96)))  # error in the interval's own sigmas
    blind, known = np.array(blind), np.array(known)
    # measured: blind median -0.40 %, 68 % within 0.5 %; known +0.11 %, 99 %, CI covers 90 %
    # (its priors, positions to 50 % of the span and a walker at 1.8 Hz pacing, carry a little
    # more load than this crowd's 42 % and 1.6-2.5 Hz: a twentieth of the 1.5-3 % shifts)
    assert np.median(blind) < -0.003  # the blind reading stays low on such bridges
    assert abs(np.median(known)) < 0.0015
    assert np.mean(np.abs(known) <= 0.005) > 0.95 > 0.8 > np.mean(np.abs(blind) <= 0.005)
    # a 95 % interval over 120 draws: binomial sd 2 %, so 99 % is beyond nominal + 2 sd.
    # Measured 108 / 120 (90 %) and std(z) 0.94; a 4-sigma-wide interval covers 120 / 120
    # with std(z) 0.46
    assert 0.85 <= np.mean(covered) <= 0.99
    assert 0.7 < np.std(z) < 1.4


def test_known_mass_shifts_follow_the_body_models():
    from pedsense.crowd.onesided import known_mass_shifts_rel
    from pedsense.signal.added_mass import (
        dynamic_mass_kg,
        person_load_nodes_kg,
        standing_pedestrian,
    )

    nodes = person_load_nodes_kg()
    assert nodes.size == 8 and np.all(np.diff(nodes) > 0)
    # 45-100 kg times sin^2 of 15-50 % of the span: between 45 * 0.21 and 100 kg
    assert 9.0 < nodes[0] and nodes[-1] < 100.0
    fixed, walker = known_mass_shifts_rel(3.0, 6000.0)
    d = dynamic_mass_kg(3.0, *standing_pedestrian(1.0)).real
    assert fixed == pytest.approx(1 - 1 / np.sqrt(1 + nodes * d / 6000.0))
    assert 0 < walker < fixed.mean()
    # twice the modal mass, about half the shift
    f2, w2 = known_mass_shifts_rel(3.0, 12000.0)
    assert f2 == pytest.approx(fixed / 2, rel=0.02) and w2 == pytest.approx(walker / 2, rel=0.02)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(InputError, match="modal mass"):
            known_mass_shifts_rel(3.0, bad)
        with pytest.raises(InputError, match="modal_mass_kg"):
            consensus(_loaded_crowd(), modal_mass_kg=bad)


def test_a_far_member_cannot_pin_the_known_mass_likelihood():
    """The fixed pedestrians' Gaussian mixture is summed in log space: a member 20 % off,
    hundreds of sigmas from every load node, keeps a finite density even without the outlier
    term, so it pulls the mode no more than a Gaussian would (it used to underflow to log 0
    and pin mu between itself and the rest, with a CI microhertz wide)."""
    from pedsense.crowd.onesided import one_sided_ml

    rng = np.random.default_rng(2)
    f = 3.59 * (1 - 0.004 * rng.random(20)) * (1 + 0.002 * rng.standard_normal(20))
    f = np.r_[f, 3.59 * 0.8]
    s, w = np.full(f.size, 0.003), np.zeros(f.size, bool)
    mu, lo, hi = one_sided_ml(f, s, w, modal_mass_kg=6000.0)
    assert abs(mu / 3.59 - 1) < 0.005 and hi - lo > 1e-3  # the outlier term absorbs it
    mu0, lo0, hi0 = one_sided_ml(f, s, w, modal_mass_kg=6000.0, outlier_fraction=0.0)
    assert np.isfinite(mu0) and hi0 - lo0 > 1e-4
    assert mu0 > 3.59 * 0.97  # pulled, as a Gaussian member would pull it, but not pinned


def test_the_coincidence_test_holds_its_false_alarm_rate_on_pure_chance():
    """Candidates scattered uniformly (no mode anywhere): the densest 2 tol window of each
    field, a sliding-window maximum, must pass the chance test in at most ~alpha of the
    fields. Priced as one fixed window (the test until 2026-12-15) it passed in
    far more: a newcomer's crowd of 12 walkers showed a 27 Hz "mode" of noise peaks."""
    import importlib

    agg = importlib.import_module("pedsense.crowd.aggregate")
    rng = np.random.default_rng(5)
    tol, alpha, background = 0.0084, 0.3, 0.2
    passed = 0
    fields = 300
    for _ in range(fields):
        x = np.sort(rng.uniform(np.log(20.0), np.log(45.0), 90))  # ~1.1 per 2 tol window
        counts = np.searchsorted(x, x + 2 * tol, side="right") - np.arange(x.size)
        i = int(np.argmax(counts))
        centre = np.array([x[i] + tol])
        ok = agg._beats_coincidence(x, centre, np.array([tol]), np.array([counts[i]]), tol,
                                    alpha, background)
        passed += bool(ok[0])
    assert passed / fields <= alpha + 0.08


def test_chance_coincidences_of_strong_modes_do_not_become_consensus_modes():
    """Real gaits' records call several peaks of the gait or the phone "modes", strong ones
    too (12 dB and more). Such a strong mode plus any other record's candidate near it used
    to skip the coincidence test; now the cluster's identified modes must beat the density
    of identified modes around them. Ten-record crowds whose records each carry three such
    scattered strong modes, and the two true modes in 80 % of records."""
    def gait_like(seed):
        pk = synthetic_peaks(10, modes=(4.0, 16.0), seed=seed, n_noise=4)
        rng = np.random.default_rng(1000 + seed)
        n = 30
        return CrowdPeaks(np.r_[pk.recording_id, np.repeat(np.arange(10), 3)],
                          np.r_[pk.frequency_hz, np.exp(rng.uniform(np.log(1.2), np.log(40.0), n))],
                          np.r_[pk.snr, rng.uniform(4.0, 30.0, n)],
                          np.r_[pk.uncertainty_hz, np.full(n, 0.02)],
                          np.r_[pk.label, np.full(n, "mode")], pk.recordings)

    def spurious_and_missed(alpha):
        return _spurious_and_missed(gait_like, 30, coincidence_alpha_modes=alpha)

    # measured: 167 spurious modes over the 30 crowds without the test, 17 with it; one
    # true mode missed either way
    before, missed_before = spurious_and_missed(None)
    after, missed_after = spurious_and_missed(0.7)
    assert before >= 100 and after <= 30
    assert missed_after <= missed_before <= 2


def test_identical_votes_make_a_mode():
    """Three recordings with the same 3.591 Hz (deck sensors, say) made no mode at all: their
    vote density is a plateau 2 tol wide, and its right end, taken as the centre, lay a whole
    tolerance above the votes (found 2026-12-22). The plateau's middle is the centre."""
    n = 3
    pk = CrowdPeaks(np.arange(n), np.full(n, 3.591), np.full(n, 24.0), np.full(n, 0.004),
                    np.full(n, "mode"), np.arange(n))
    for tol in (0.006, 0.01, 0.02):
        (m,) = consensus(pk, tolerance_rel=tol, estimator="trimmed-mean").modes
        assert m.frequency_hz == pytest.approx(3.591, rel=1e-9) and m.support == 3
    # two groups of identical votes 3 tol apart: two modes, each at its votes
    f = np.r_[np.full(3, 3.591), np.full(3, 3.591 * 1.03)]
    pk2 = CrowdPeaks(np.arange(6), f, np.full(6, 24.0), np.full(6, 0.004), np.full(6, "mode"),
                     np.arange(6))
    modes = consensus(pk2, tolerance_rel=0.01, estimator="trimmed-mean").modes
    assert [round(m.frequency_hz, 4) for m in modes] == [3.591, round(3.591 * 1.03, 4)]
