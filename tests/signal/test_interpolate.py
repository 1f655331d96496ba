"""Log-parabola accuracy: closed-form sinusoids, and the GUIDE §6 figure measured over many seeds."""

import numpy as np
import pytest
from sigfixtures import FS, ambient_mode, time_axis

from pedsense.signal import spectrum
from pedsense.signal.interpolate import HANN_LOG_PARABOLA_BIAS_BINS, log_parabola
from pedsense.signal.peaks import noise_floor


def _top_bin(s, f_hz, half_width_hz):
    """Index of the strongest bin of ``s`` within ``half_width_hz`` of ``f_hz``."""
    sel = np.abs(s.frequency_hz - f_hz) < half_width_hz
    return int(np.flatnonzero(sel)[np.argmax(s.amplitude[sel])])


def _estimate(x, f_true):
    s = spectrum(x, FS)
    k = _top_bin(s, f_true, 0.3)
    return s, log_parabola(s, k, noise_floor(s))


@pytest.mark.parametrize("offset", [0.0, 0.13, 0.27, 0.41, 0.5])
def test_noise_free_off_bin_sinusoid_recovered_far_below_a_bin(offset):
    t = time_axis(22.0)
    f_true = (100 + offset) / 22.0
    s, sub = _estimate(np.sin(2 * np.pi * f_true * t + 0.4), f_true)
    err_bins = abs(sub.frequency_hz - f_true) / s.resolution_hz
    assert err_bins <= HANN_LOG_PARABOLA_BIAS_BINS + 1e-3
    # the FFT bin alone is off by the offset itself
    assert abs(s.frequency_hz[round(100 + offset)] - f_true) / s.resolution_hz == pytest.approx(
        min(offset, 1 - offset) if offset <= 0.5 else 1 - offset, abs=1e-9)


def test_log_parabola_median_error_at_10db_snr_matches_guide_over_many_seeds():
    """GUIDE §6: 0.02 % median / 0.05 % 95th pct at 10 dB SNR on 22 s records (Δf = 1/22 Hz).

    SNR here is signal power over noise power in the time domain (10 dB), random
    frequencies 3-4 Hz (around the paper's f_b1) and phases, 300 seeds. Measured
    (400 seeds): median 0.014 %, 95th pct 0.031 %; the FFT bin 0.31 % / 0.62 %.
    """
    t = time_axis(22.0)
    errs, z = [], []
    for seed in range(300):
        rng = np.random.default_rng(seed)
        f_true = rng.uniform(3.0, 4.0)
        a = 1.0
        sigma = np.sqrt(a**2 / 2 / 10.0)
        x = a * np.sin(2 * np.pi * f_true * t + rng.uniform(0, 2 * np.pi)) + sigma * rng.standard_normal(t.size)
        _, sub = _estimate(x, f_true)
        errs.append(abs(sub.frequency_hz - f_true) / f_true * 100)
        z.append(abs(sub.frequency_hz - f_true) / sub.uncertainty_hz)
    errs = np.array(errs)
    assert np.median(errs) <= 0.02
    assert np.percentile(errs, 95) <= 0.05
    # the reported uncertainty is not overconfident: >= 90 % within 2 sigma
    assert np.mean(np.array(z) <= 2.0) >= 0.9


def test_fft_bin_estimate_is_an_order_of_magnitude_worse():
    t = time_axis(22.0)
    rng = np.random.default_rng(0)
    e_bin, e_lp = [], []
    for _ in range(100):
        f_true = rng.uniform(2.0, 40.0)
        s, sub = _estimate(np.sin(2 * np.pi * f_true * t), f_true)
        k = int(np.argmax(s.amplitude))
        e_bin.append(abs(s.frequency_hz[k] - f_true) / f_true)
        e_lp.append(abs(sub.frequency_hz - f_true) / f_true)
    assert np.median(e_lp) < 0.1 * np.median(e_bin)


def test_low_snr_peak_reports_larger_uncertainty():
    t = time_axis(22.0)
    rng = np.random.default_rng(1)
    noise = rng.standard_normal(t.size)
    _, strong = _estimate(np.sin(2 * np.pi * 7.123 * t) + 0.01 * noise, 7.123)
    _, weak = _estimate(0.05 * np.sin(2 * np.pi * 7.123 * t) + 0.1 * noise, 7.123)
    assert weak.uncertainty_hz > 3 * strong.uncertainty_hz


def test_mode_fit_on_ambient_response_near_the_variance_floor():
    from pedsense.signal.interpolate import fit_mode

    f0, xi, duration = 5.0, 0.02, 30.0
    crb = np.sqrt(xi / (2 * np.pi * f0 * duration))  # GUIDE §4 output-only floor, relative
    errs = {"boxcar": [], "hann": []}
    u_over_floor = {"boxcar": [], "hann": []}
    top = []
    for seed in range(40):
        x, f_true = ambient_mode(seed, f0, xi, duration)
        for window in errs:
            s = spectrum(x, FS, window=window)
            k = _top_bin(s, f0, 1.0)
            fit = fit_mode(s, k)
            assert fit is not None
            errs[window].append(fit.frequency_hz / f_true - 1)
            u_over_floor[window].append(fit.uncertainty_hz / (crb * f0))
            if window == "hann":
                top.append(s.frequency_hz[k] / f_true - 1)
                assert fit.half_bandwidth_hz < 0.06 * fit.frequency_hz
    box, hann = np.array(errs["boxcar"]), np.array(errs["hann"])
    # measured over 60 seeds: boxcar mean +0.12 %, std 1.2x the floor; Hann std 2.2x; top bin 3.5x
    assert abs(box.mean()) < 0.003
    assert box.std() < 1.6 * crb
    assert box.std() < 0.8 * hann.std()
    assert box.std() < 0.6 * np.std(top)
    # the reported sigma is the floor sqrt(xi f0 / (2 pi T)) (in Hz), read with the fitted
    # half-bandwidth, times the fit window's factor (+-0.5 Hz holds ~5 half-bandwidths: about
    # 1.3): median 1.1x (boxcar) and 1.0x (Hann) of the closed form over these 40 seeds (0.85x
    # and 0.78x without the factor, as the fitted bandwidth runs somewhat low); a sigma
    # inflated 3x would sit at ~2.5x
    for window, ratio in u_over_floor.items():
        assert 0.65 < np.median(ratio) < 1.6, window


def _periodogram(f0, xi, duration, seed, peak_over_background=100.0):
    """An ambient single-mode periodogram drawn exactly: the expected acceleration response on a
    flat background, times independent Exp(1) ordinates (a stationary record's periodogram)."""
    from pedsense.signal.types import Spectrum

    df = 1.0 / duration
    f = np.arange(0.0, 50.0 + df / 2, df)
    g = xi * f0
    S = (f / f0) ** 4 / ((f0**2 - f**2) ** 2 / (4 * f0**2) + g**2)
    S = S / S.max() * peak_over_background + 1.0
    P = S * np.random.default_rng(seed).exponential(size=f.size)
    return Spectrum(f, np.sqrt(P), df, df, "amplitude", "boxcar", FS, int(duration * FS))


@pytest.mark.parametrize(("f0", "xi"), [(7.0, 0.03), (25.0, 0.03)])
def test_a_damped_modes_fit_uncertainty_counts_its_window(f0, xi):
    """The fit sees +-max(15 bins, 8 % of f): 2.7 half-bandwidths of a 3 %-damped mode at 7 Hz
    in a 30 s record (25 Hz: 2.7 too), where its frequency scatters 1.7x (1.5x) the variance
    floor over 200 draws, not 1x. The reported sigma carries the window's factor
    (interpolate.FIT_WINDOW_FACTORS, from the Fisher information of the fit's model): median
    sigma / scatter 0.79 (1.07), 0.52 (0.63) without it; within +-1.96 sigma 79 % (92 %),
    65 % (80 %) without it. Some fits collapse onto one ripple (a tiny fitted bandwidth) and
    report the bias bound alone: the rest of the 7 Hz shortfall."""
    from pedsense.signal.interpolate import fit_mode

    duration = 30.0
    est, u = [], []
    for seed in range(200):
        spec = _periodogram(f0, xi, duration, seed)
        k = int(round(f0 * duration))
        k += int(np.argmax(spec.amplitude[k - 3:k + 4])) - 3
        fit = fit_mode(spec, k)
        if fit is not None:
            est.append(fit.frequency_hz)
            u.append(fit.uncertainty_hz)
    est, u = np.array(est), np.array(u)
    assert est.size >= 190
    scatter = np.std(est)
    assert scatter > 1.3 * np.sqrt(xi * f0 / (2 * np.pi * duration))   # the window costs
    assert 0.7 < np.median(u) / scatter < 1.3
    assert np.mean(np.abs(est - f0) <= 1.96 * u) > 0.75


def test_mode_fit_with_the_body_gain_removes_the_tilt_bias():
    """A walker's phone sees the mode through the body's |H|^2 (slope ~ -2.4 at 6.5 Hz).

    On the expected (noise-free) periodogram of a 1.8 %-damped mode seen through the
    walking body model, the plain fit is pulled low by the tilt, the fit that knows the
    gain is not (the tilt moves the spectrum's own peak by only 0.05 %).
    """
    from dataclasses import replace

    from pedsense.signal.added_mass import body_power_gain, walking_pedestrian
    from pedsense.signal.interpolate import fit_mode

    f0, xi, duration = 6.52, 0.018, 20.0
    t = time_axis(duration)
    s = spectrum(np.random.default_rng(0).standard_normal(t.size), FS, window="boxcar")
    f = s.frequency_hz
    gain = body_power_gain(*walking_pedestrian(75.0, 2.0))
    mode = f**4 / ((f0**2 - f**2) ** 2 + (2 * xi * f0 * f) ** 2)
    power = gain(f) * mode + 1e-3 * mode.max()
    s = replace(s, amplitude=np.sqrt(power))
    k = int(np.argmax(np.where(np.abs(f - f0) < 0.5, power, 0.0)))
    plain = fit_mode(s, k)
    with_gain = fit_mode(s, k, gain=gain)
    assert plain is not None and with_gain is not None
    assert plain.frequency_hz / f0 - 1 < -0.002
    assert abs(with_gain.frequency_hz / f0 - 1) < 0.0005
    # a gain of the wrong shape is refused, not silently used
    assert fit_mode(s, k, gain=lambda ff: np.ones(3)) is None


def test_mode_fit_can_leave_a_forced_line_out():
    """A forced line 0.41 Hz above a 5 Hz ambient mode (a passer-by's pacing harmonic in a
    fixed sensor's record), inside the fit's window: the single-mode model cannot explain
    it, and the plain fit fails (measured: 12 of 12). Leaving the line's bins out fits the
    mode at its variance floor."""
    from pedsense.signal.interpolate import fit_mode

    f0, xi, duration, f_line = 5.0, 0.01, 30.0, 5.413
    crb = np.sqrt(xi / (2 * np.pi * f0 * duration))
    plain, excluded = 0, []
    for seed in range(12):
        x, f_true = ambient_mode(seed, f0, xi, duration)
        t = np.arange(x.size) / FS
        x = x + 3.0 * np.std(x) * np.sin(2 * np.pi * f_line * t + seed)
        s = spectrum(x, FS, window="boxcar")
        k = _top_bin(s, f0, 0.15)
        plain += fit_mode(s, k) is not None
        b = fit_mode(s, k, exclude_hz=(f_line,), exclude_half_width_hz=0.36)
        assert b is not None
        excluded.append(b.frequency_hz / f_true - 1)
    assert plain <= 3
    assert np.sqrt(np.mean(np.square(excluded))) < 2.0 * crb
    # the peak's own bin left out: no fit rather than a fit of something else
    assert fit_mode(s, k, exclude_hz=(s.frequency_hz[k],), exclude_half_width_hz=0.1) is None


def test_mode_fit_accepts_a_centre_several_bins_from_the_top_ripple():
    """A random response's top ripple can lie 1.5-3 half-bandwidths from the mode's centre.

    With the old limit (1.5 g: 3.4 and 4.5 bins here) the fit was rejected on 5 of
    these 400 records (xi = 1.5-2 %, 30 s), whose top ripple lay beyond it, and
    identify then fell back on the ripple itself.
    """
    from pedsense.signal.interpolate import fit_mode

    rejected, errs = 0, []
    for xi in (0.015, 0.02):
        crb = np.sqrt(xi / (2 * np.pi * 5.0 * 30.0))
        for seed in range(200):
            x, f_true = ambient_mode(seed, 5.0, xi, 30.0)
            s = spectrum(x, FS, window="boxcar")
            k = _top_bin(s, 5.0, 1.0)
            fit = fit_mode(s, k)
            if fit is None:
                rejected += 1
            else:
                errs.append((fit.frequency_hz / f_true - 1) / crb)
    assert rejected == 0
    # the spread of all 400 centres, the far-moved ones included, stays near the floor
    # (measured 1.28 and 1.33x at xi = 1.5 and 2 %)
    assert np.std(errs) < 1.6


@pytest.mark.parametrize("split_bins", [0.5, 1.0, 3.0])
def test_split_mode_fit_recovers_the_centre_of_an_exact_two_hump_spectrum(split_bins):
    """The expected periodogram of a moving sensor's mode: the mean of the mode term at
    f -+ split (closed form, no noise). The split fit returns its centre and bandwidth, where
    a fit without the split reads the pair as one broader mode; its uncertainty is
    SPLIT_FIT_UNCERTAINTY_FACTOR variance floors."""
    from dataclasses import replace

    from pedsense.signal.interpolate import SPLIT_FIT_UNCERTAINTY_FACTOR, fit_mode

    f0, g0, duration = 14.373, 0.05, 22.0
    t = time_axis(duration)
    s = spectrum(np.random.default_rng(0).standard_normal(t.size), FS, window="boxcar")
    f = s.frequency_hz
    split = split_bins * s.resolution_hz

    def mode(ff):
        return (ff / f0) ** 4 / ((f0**2 - ff**2) ** 2 / (4 * f0**2) + g0**2)

    power = 0.5 * (mode(f - split) + mode(f + split)) + 1e-4 * mode(f0)
    s = replace(s, amplitude=np.sqrt(power))
    k = int(np.argmin(np.abs(f - f0)))
    fit = fit_mode(s, k, split_hz=split)
    plain = fit_mode(s, k)
    assert fit is not None and plain is not None
    assert fit.frequency_hz == pytest.approx(f0, abs=0.02 * s.resolution_hz)
    assert fit.half_bandwidth_hz == pytest.approx(g0, rel=0.02)
    assert plain.half_bandwidth_hz > 1.02 * g0
    floor = np.sqrt(fit.half_bandwidth_hz / (2 * np.pi * duration))
    assert fit.uncertainty_hz == pytest.approx(SPLIT_FIT_UNCERTAINTY_FACTOR * floor, rel=1e-9)


def test_the_compiled_box_bfgs_finds_what_scipys_lbfgsb_finds(monkeypatch):
    """``fit_mode`` minimises its likelihood with a compiled active-set BFGS (9x faster than
    scipy's L-BFGS-B there, whose Python bookkeeping cost 8x the likelihood per evaluation).
    On 30 ambient single-mode records at three dampings both keep or refuse the same fits
    and 28 centres agree within 5e-4 of their uncertainty; the other two (measured 0.13 and
    0.5 sigma) are likelihoods with two basins, where the two searches' paths part."""
    from scipy.optimize import minimize

    import pedsense.signal.interpolate as ip

    def lbfgsb(th0, f_lo, f_hi, res, ff, pw, lnf, gn, split):
        def nll(th):
            grad = np.empty(5)
            return ip._whittle_nll(np.asarray(th, float), ff, pw, lnf, gn, grad, split), grad

        bounds = [(f_lo, f_hi), (np.log(1e-3 * res), np.log(50 * res)), (None, None),
                  (None, None), (-4.0, 4.0)]
        r = minimize(nll, th0, method="L-BFGS-B", jac=True, bounds=bounds,
                     options={"maxiter": 400})
        return ip._FitResult(r.x, float(r.fun))

    ratios = []
    for seed in range(30):
        xi = (0.003, 0.01, 0.02)[seed % 3]
        x, _ = ambient_mode(seed, 5.0, xi, 30.0)
        s = spectrum(x, FS)
        k = _top_bin(s, 5.0, 1.0)
        new = ip.fit_mode(s, k)
        with monkeypatch.context() as m:
            m.setattr(ip, "_fit", lbfgsb)
            ref = ip.fit_mode(s, k)
        assert (new is None) == (ref is None), seed
        if new is not None:
            ratios.append(abs(new.frequency_hz - ref.frequency_hz) / ref.uncertainty_hz)
    ratios = np.array(ratios)
    assert ratios.size >= 25
    assert np.median(ratios) < 1e-3
    assert np.mean(ratios < 0.01) >= 0.9 and ratios.max() < 1.0, ratios


def test_the_box_bfgs_stays_in_its_box():
    """A mode centred beyond the window's edge: the centre stops on its bound, the slope
    of the background on its own (+-4), and the value is the box's least."""
    import pedsense.signal.interpolate as ip

    ff = np.linspace(4.0, 5.0, 41)
    fc, g = 5.3, 0.05
    mode = (ff / fc) ** 4 / ((fc**2 - ff**2) ** 2 / (4 * fc**2) + g**2)
    pw = mode / mode.max() + 1e-3 * (ff / 4.5) ** 6  # a steep background: slope 6 > 4
    lnf, gn = np.log(ff / 4.5), np.ones_like(ff)
    th0 = np.array([4.5, np.log(0.03), np.log(1e-3), np.log(1e-3), 0.0])
    r = ip._fit(th0, float(ff[1]), float(ff[-2]), 0.025, ff, pw, lnf, gn, 0.0)
    assert float(ff[1]) <= r.x[0] <= float(ff[-2]) and -4.0 <= r.x[4] <= 4.0
    assert r.x[0] == pytest.approx(float(ff[-2]))  # pressed against the window's edge
    grad = np.empty(5)
    assert ip._whittle_nll(r.x, ff, pw, lnf, gn, grad, 0.0) == pytest.approx(r.fun)
    for dx in np.eye(5) * 1e-4:  # no feasible nudge improves it
        x = np.clip(r.x + dx, [ff[1], -np.inf, -np.inf, -np.inf, -4], [ff[-2], np.inf, np.inf,
                                                                         np.inf, 4])
        assert ip._whittle_nll(x, ff, pw, lnf, gn, grad, 0.0) >= r.fun - 1e-6


def _log_parabola_reference(s, k, floor):
    """The one-bin formulas written out (the code before ``log_parabola_many``)."""
    from pedsense.signal.interpolate import (
        CLUSTER_SIGMA_PER_EXCESS_BIN,
        HANN_TONE_SPREAD_BINS,
    )

    a, df = s.amplitude, s.bin_spacing_hz
    if k <= 0 or k >= a.size - 1:
        return s.frequency_hz[k], a[k], 0.5 * df
    al, be, ga = np.log(a[k - 1:k + 2])
    den = al - 2 * be + ga
    if not den < 0:
        return s.frequency_hz[k], a[k], 0.5 * df
    p = float(np.clip(0.5 * (al - ga) / den, -0.5, 0.5))
    lo, hi = max(k - 5, 0), min(k + 6, a.size)
    w = a[lo:hi] ** (2 if s.kind == "amplitude" else 1)
    i = np.arange(lo, hi)
    mu = np.sum(w * i) / np.sum(w)
    spread = np.sqrt(max(np.sum(w * (i - mu) ** 2) / np.sum(w) - HANN_TONE_SPREAD_BINS**2, 0))
    var = HANN_LOG_PARABOLA_BIAS_BINS**2 + (CLUSTER_SIGMA_PER_EXCESS_BIN * spread) ** 2
    snr = a[k - 1:k + 2] / floor[k - 1:k + 2]
    sig = 1 / (np.sqrt(2 * np.log(2)) * snr) if s.kind == "amplitude" \
        else 2 / (np.sqrt(2 * np.log(2)) * np.sqrt(snr))
    var += np.sum((np.array([0.5 - p, 2 * p, -(0.5 + p)]) / den * sig) ** 2)
    return s.frequency_hz[k] + p * df, np.exp(be - 0.25 * (al - ga) * p), np.sqrt(var) * df


def test_the_array_forms_match_the_one_bin_formulas():
    """``find_peaks`` interpolates all peaks of a spectrum at once (``log_parabola_many``,
    ``excess_spread_bins_many``): each peak and every bin, the spectrum's ends included,
    agree with the one-bin formulas written out, for amplitude and PSD spectra."""
    from pedsense.signal.interpolate import log_parabola_many
    from pedsense.signal.peaks import find_peaks

    t = time_axis(20.0)
    x = np.random.default_rng(3).standard_normal(t.size) + np.sin(2 * np.pi * 4.2 * t)
    for s in (spectrum(x, FS), spectrum(x, FS, kind="psd")):
        floor = noise_floor(s)
        ks = np.arange(s.amplitude.size)
        got = np.column_stack(log_parabola_many(s, ks, floor)[:3])
        want = np.array([_log_parabola_reference(s, int(k), floor) for k in ks])
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0)
        peaks = find_peaks(s, floor=floor, min_snr_db=0.0)
        assert len(peaks) > 10
        for p in peaks:
            k = int(np.argmin(np.abs(s.frequency_hz - p.bin_frequency_hz)))
            np.testing.assert_allclose((p.frequency_hz, p.amplitude, p.uncertainty_hz),
                                       _log_parabola_reference(s, k, floor), rtol=1e-12)
