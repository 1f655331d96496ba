"""Pacing rate of a walker (or jumper) and its harmonics k * f_p, so they stay out of the bridge frequencies.

The walking force is periodic (paper Eq. 4: harmonics at f_p, 2 f_p, 3 f_p), so
a walker's record carries a harmonic comb. :func:`find_pacing` scores every
strong peak in the pacing range as a fundamental by how well the spectrum shows
its harmonics (a missing harmonic costs, so f_p/2 and 2 f_p lose to f_p) and
refines f_p by least squares through the observed harmonics. Peaks within
``+-blank`` of an observed k * f_p are then labelled ``pacing`` (GUIDE.md §6:
blanking +-0.12 Hz turned a 0 % single-crossing hit rate into ~100 %).

A rigid-ground baseline of the same person (paper §3.4) gives the pedestrian's
own spectral lines directly: :func:`baseline_lines` lists them for masking.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pedsense.recordings.recording import Recording
from pedsense.signal.interpolate import HANN_TONE_SPREAD_BINS
from pedsense.signal.peaks import find_peaks, noise_floor, resolve_band, snr_db_at
from pedsense.signal.spectrum import spectrum
from pedsense.signal.types import Peak, Spectrum

#: An open-ended comb (:attr:`PacingEstimate.open_ended`) is blanked up to this frequency, the
#: top of the comb's own scoring (``find_pacing``'s ``max_harmonic_hz``).
OPEN_COMB_TOP_HZ = 25.0
#: Search range for the pacing (or jumping) fundamental: slow walk .. running.
PACING_RANGE_HZ = (1.2, 3.5)
#: Half-width of the blanking around each pacing harmonic (GUIDE.md §6).
BLANK_HZ = 0.12


@dataclass(frozen=True)
class PacingEstimate:
    """A harmonic comb: fundamental ``pacing_hz``, the observed harmonics ``(k, frequency_hz, snr_db)``."""

    pacing_hz: float
    harmonics: tuple[tuple[int, float, float], ...]
    score_db: float
    #: odd multiples of the stride rate f_p / 2 seen in the record (a phone in a trouser
    #: pocket swings with the leg once per stride); empty for an ordinary comb
    stride_lines_hz: tuple[float, ...] = ()
    #: spread (standard deviation, Hz) per unit of harmonic order of a comb whose cadence
    #: wanders (a real gait: the step rate drifts over a long record, and line k spreads k
    #: times as far); 0 for a steady comb (:func:`cadence_wander_hz`, :func:`wander_half_width_hz`)
    wander_hz: float = 0.0
    #: power centroid of the fundamental's cluster where the cadence wanders (the blanks of
    #: a wandering comb are centred on its multiples); None for a steady comb
    wander_centre_hz: float | None = None
    #: how far from the centroid the fundamental's cluster reaches (10 dB over the floor,
    #: within 10 % of f_p, plus one bin): the blank of line 1 (the start and stop of a walk,
    #: where the step rate ramps, put its wings further out than the wander sigma suggests)
    wander_extent_hz: float = 0.0
    #: the comb's lines ran up to the last harmonic its search scored (8, or 25 Hz), so it
    #: may go on above: a real gait's does (:func:`harmonic_of` blanks it to
    #: :data:`OPEN_COMB_TOP_HZ`)
    open_ended: bool = False

    @property
    def highest_harmonic(self) -> int:
        return max(k for k, _, _ in self.harmonics)


def peak_near(peaks: list[Peak], f_hz: float, tol_hz: float, *, min_snr_db: float = -np.inf,
              nearest: bool = False) -> Peak | None:
    """The peak within ``tol_hz`` of ``f_hz`` (at least ``min_snr_db`` above the floor): the
    strongest, or with ``nearest`` the closest; ``None`` if there is none."""
    near = [p for p in peaks if abs(p.frequency_hz - f_hz) <= tol_hz and p.snr_db >= min_snr_db]
    if not near:
        return None
    if nearest:
        return min(near, key=lambda p: abs(p.frequency_hz - f_hz))
    return max(near, key=lambda p: p.snr)


def blank_half_width_hz(resolution_hz: float, blank_hz: float = BLANK_HZ) -> float:
    """Blanking half-width: ``blank_hz``, widened to 2.5 bins for short records."""
    return max(float(blank_hz), 2.5 * float(resolution_hz))


def find_pacing(
    spec: Spectrum,
    peaks: list[Peak],
    floor: np.ndarray,
    *,
    band_hz: tuple[float, float],
    pacing_range_hz: tuple[float, float] = PACING_RANGE_HZ,
    min_fundamental_snr_db: float = 10.0,
    min_harmonic_snr_db: float = 10.0,
    missing_penalty_db: float = 6.0,
    max_harmonic: int = 8,
    max_harmonic_hz: float = OPEN_COMB_TOP_HZ,
    require_third: bool = True,
    lines_without_second: int = 0,
) -> PacingEstimate | None:
    """Best harmonic comb among the ``peaks``, or ``None`` when no candidate shows f_p, 2 f_p and 3 f_p.

    A candidate fundamental f (a peak in ``pacing_range_hz`` at least
    ``min_fundamental_snr_db`` above the floor) is scored as the sum over
    k = 1..K (k f below the band top and ``max_harmonic_hz``) of
    ``clip(SNR_k, 0, 40) - missing_penalty_db`` where SNR_k is the strongest
    SNR within a tolerance ``max(1.5 bins, 1.5 % of k f)`` of k f. It is accepted
    only if its second and (when inside the band) third harmonics are detected
    peaks at ``min_harmonic_snr_db`` (the third only with ``require_third``: relaxed
    when the user says the pedestrian walks); a symmetric pair of peaks about
    k f (:func:`_sideband_pair`) stands in for a missing line. Each comb is also tried
    centred on half of every peak that could be its second harmonic (with a fundamental
    peak within the k = 1 tolerance): in a short record the fundamental's peak can sit a
    bin off. With ``lines_without_second`` = n > 0 a comb whose 2 f_p is missing passes
    when n of its lines k >= 3 are seen (a body's gait, whose second line can vanish from
    a stretch of a real walk: used only for records that move at a gait's level). f_p is the least-squares fit k f_p ~ f_k through the observed harmonics,
    weighted by their amplitude SNR.
    """
    res = spec.resolution_hz
    hi = band_hz[1]
    cands = [p for p in peaks
             if pacing_range_hz[0] <= p.frequency_hz <= pacing_range_hz[1]
             and p.snr_db >= min_fundamental_snr_db]
    # a comb may also be centred on half its second harmonic: in a short record the
    # fundamental's peak can sit a bin off (pulled by a nearby bridge resonance), which moves
    # 3 f_p out of its window while f_2 / 2 keeps it in
    # (measured: on 600 blind crowd trials it recovered 2 f_b1 and changed nothing else but
    # one f_b2 either way; on 900 single records of validate it found no new false comb)
    centres = [(c, c.frequency_hz) for c in cands]
    for p2 in peaks:
        f0 = 0.5 * p2.frequency_hz
        if not (pacing_range_hz[0] <= f0 <= pacing_range_hz[1]
                and p2.snr_db >= min_harmonic_snr_db):
            continue
        first = peak_near(cands, f0, max(1.5 * res, 0.015 * f0))
        if first is not None:
            centres.append((first, f0))
    def comb(cand: Peak, f0: float) -> PacingEstimate | None:
        kmax = int(min(max_harmonic, np.floor(min(hi, max_harmonic_hz) / f0)))
        if kmax < 2:
            return None
        score = 0.0
        found: list[tuple[int, float, float]] = [(1, cand.frequency_hz, cand.snr_db)]
        for k in range(1, kmax + 1):
            tol = max(1.5 * res, 0.015 * k * f0)
            if k == 1:
                s = cand.snr_db
            else:
                pk = peak_near(peaks, k * f0, tol)
                pair = None if pk is not None else _sideband_pair(peaks, k * f0, tol, res,
                                                      min_harmonic_snr_db)
                if pk is not None:
                    s = pk.snr_db
                    if s >= min_harmonic_snr_db:
                        found.append((k, pk.frequency_hz, s))
                elif pair is not None:
                    s = pair[1]
                    found.append((k, pair[0], s))
                else:
                    s = snr_db_at(spec, floor, k * f0, tol)
            score += float(np.clip(s, 0.0, 40.0)) - missing_penalty_db
        seen = {k for k, _, _ in found}
        # f_p and 2 f_p are required, and 3 f_p where it lies in the band: a strong bridge mode
        # plus one random peak near its double must not pass as a walker
        if 2 not in seen:
            if lines_without_second <= 0 or sum(k >= 3 for k in seen) < lines_without_second:
                return None
        elif require_third and kmax >= 3 and 3 not in seen:
            return None
        ks = np.array([k for k, _, _ in found], float)
        fs = np.array([f for _, f, _ in found], float)
        # least squares weighted by the lines' amplitude SNR: in a long record the +-1.5 %
        # tolerance of a high harmonic spans many bins and may catch a noise peak, which must
        # not pull f_p (measured: 1.8095 Hz for an exact 1.8 Hz comb over 300 s, unweighted)
        w = 10.0 ** (np.array([sn for _, _, sn in found], float) / 20.0)
        fp = float(np.sum(w * ks * fs) / np.sum(w * ks**2))
        capped = kmax < np.floor(hi / f0)  # stopped by the search's cap, not by the band
        top = max(k for k, _, _ in found)
        return PacingEstimate(pacing_hz=fp, harmonics=tuple(found), score_db=score,
                              open_ended=bool(capped and top == kmax and kmax - 1 in seen))

    best: PacingEstimate | None = None
    for cand, f0 in centres:
        est = comb(cand, f0)
        if est is not None and (best is None or est.score_db > best.score_db):
            best = est
    if best is None:
        return None
    # a comb on a multiple of the cadence: 2 f_p (a window where the odd step harmonics are
    # weak, the even ones strong: its 25 Hz span holds more strong lines than f_p's eight
    # harmonics) or 1.5 f_p (a front pocket's stride lines 1.5, 3, 4.5 f_p). Then the two
    # lines of the finer comb that the coarser one does not explain are there, strong: the
    # cadence is the finer comb's (measured on real walks over a simulated bridge: the
    # cadence itself and its odd multiples were reported as bridge modes)
    f = best.pacing_hz

    def strong_line(g: float) -> Peak | None:
        return peak_near(peaks, g, max(1.5 * res, 0.015 * g), min_snr_db=min_harmonic_snr_db)

    for ratio, off_comb in ((0.5, (1, 3)), (2.0 / 3.0, (1, 2))):
        g = ratio * f
        if not pacing_range_hz[0] <= g <= pacing_range_hz[1]:
            continue
        first = strong_line(g)
        if first is None or first.snr_db < min_fundamental_snr_db:
            continue
        if all(strong_line(k * g) is not None for k in off_comb):
            finer = comb(first, g)
            if finer is not None:
                return finer
    return best


def _sideband_pair(
    peaks: list[Peak], f: float, tol: float, res: float, min_snr_db: float,
    max_offset_bins: float = 4.0,
) -> tuple[float, float] | None:
    """A pair of peaks placed symmetrically about ``f`` (midpoint within ``tol``), or ``None``.

    A walker's phone moves through the mode shapes that carry a force harmonic, so
    the harmonic's line may split into sidebands at ``k f_p +- n v / L`` with little
    left at its centre (measured: the 2nd harmonic of a 2.3 Hz gait on a 20 m span
    as two peaks 0.18 Hz either side of 4.6 Hz). Returns the midpoint and the weaker
    peak's SNR (dB); offsets up to ``max_offset_bins`` resolutions.
    """
    side = [p for p in peaks if tol < abs(p.frequency_hz - f) <= max_offset_bins * res + tol
            and p.snr_db >= min_snr_db]
    lo = [p for p in side if p.frequency_hz < f]
    hi = [p for p in side if p.frequency_hz > f]
    best: tuple[float, float] | None = None
    for a in lo:
        for b in hi:
            mid = 0.5 * (a.frequency_hz + b.frequency_hz)
            if abs(mid - f) <= tol:
                cand = (mid, min(a.snr_db, b.snr_db))
                if best is None or cand[1] > best[1]:
                    best = cand
    return best


#: Stride search: the fundamental of a leg-swing comb (half the pacing rate).
STRIDE_RANGE_HZ = (PACING_RANGE_HZ[0] / 2, PACING_RANGE_HZ[1] / 2)


def find_stride_pacing(
    spec: Spectrum,
    floor: np.ndarray,
    *,
    band_hz: tuple[float, float],
    min_snr_db: float = 10.0,
    min_step_snr_db: float = 15.0,
) -> PacingEstimate | None:
    """Pacing from a stride comb: lines at f_s, 2 f_s, 3 f_s with f_p = 2 f_s the strongest.

    A phone in a front pocket follows the thigh, which swings once per stride,
    so the record shows the stride rate f_s = f_p / 2 and its odd multiples
    beside the step harmonics; the f_p, 2 f_p, 3 f_p comb may then be too weak
    at 2 f_p and 3 f_p. Used only when no ordinary comb is found.
    """
    lo = max(spec.frequency_hz[1], STRIDE_RANGE_HZ[0] * 0.9)
    peaks = find_peaks(spec, band_hz=(lo, band_hz[1]), floor=floor)
    res = spec.resolution_hz
    best: PacingEstimate | None = None
    for cand in peaks:
        fs0 = cand.frequency_hz
        if not (STRIDE_RANGE_HZ[0] <= fs0 <= STRIDE_RANGE_HZ[1]) or cand.snr_db < min_snr_db:
            continue
        lines = []
        for k in (1, 2, 3):
            pk = peak_near(peaks, k * fs0, max(1.5 * res, 0.015 * k * fs0))
            if pk is None:
                break
            lines.append((k, pk))
        if len(lines) < 3:
            continue
        step = lines[1][1]
        if step.snr_db < min_step_snr_db or step.snr < max(lines[0][1].snr, lines[2][1].snr):
            continue
        ks = np.array([k for k, _ in lines], float)
        fr = np.array([p.frequency_hz for _, p in lines], float)
        fp = 2.0 * float(np.sum(ks * fr) / np.sum(ks**2))
        score = float(sum(np.clip(p.snr_db, 0.0, 40.0) for _, p in lines))
        est = PacingEstimate(
            pacing_hz=fp,
            harmonics=((1, step.frequency_hz, step.snr_db),),
            score_db=score,
            stride_lines_hz=(lines[0][1].frequency_hz, lines[2][1].frequency_hz),
        )
        if best is None or est.score_db > best.score_db:
            best = est
    return best


def _prepare(recording: Recording, band_hz: tuple[float, float | None]):
    spec = spectrum(recording)
    band = resolve_band(spec, band_hz)
    floor = noise_floor(spec)
    peaks = find_peaks(spec, band_hz=band, floor=floor)
    return spec, band, floor, peaks


def estimate_pacing_hz(
    recording: Recording, *, band_hz: tuple[float, float | None] = (1.0, None)
) -> float | None:
    """Pacing (or repeated-jump) rate of the pedestrian in ``recording`` in Hz, ``None`` if there is no comb.

    Uses the Hann amplitude spectrum of the longest continuous segment.
    """
    spec, band, floor, peaks = _prepare(recording.longest_segment(), band_hz)
    est = find_pacing(spec, peaks, floor, band_hz=band)
    if est is None:
        est = find_stride_pacing(spec, floor, band_hz=band)
    return None if est is None else est.pacing_hz


def harmonic_of(frequency_hz: float, pacing: PacingEstimate, half_width_hz: float) -> int | None:
    """The harmonic number k if ``frequency_hz`` lies within ``half_width_hz`` of k f_p (k up to the
    highest observed harmonic, at least 3), else ``None``."""
    kmax = max(3, pacing.highest_harmonic)
    if pacing.open_ended:
        # the comb's last two scored harmonics are there: its lines go on above (measured on
        # real walks over a simulated bridge: 9-15 f_p reported as bridge modes), up to where
        # the comb is scored (above it a gait's lines are weak, and user1's walk with a
        # strongly excited bridge shows f_b3 at 32.34 Hz = 19.0 f_p)
        kmax = max(kmax, int(OPEN_COMB_TOP_HZ / pacing.pacing_hz))
    fp, w = pacing.pacing_hz, pacing.wander_hz
    k = int(round(frequency_hz / fp))
    if 1 <= k <= kmax and abs(frequency_hz - k * fp) <= half_width_hz:
        return k
    if w > 0 and pacing.wander_centre_hz is not None:
        c = pacing.wander_centre_hz
        k = int(round(frequency_hz / c))
        if 1 <= k <= kmax and abs(frequency_hz - k * c) <= max(
                half_width_hz, wander_half_width_hz(pacing, k)):
            # line k's blank grows with k and the high ones overlap: where the odd multiples
            # of c / 2 are blanked too (stride lines), a peak nearer one of them is labelled
            # that stride line (k = 0), not harmonic k (measured on the four Oxford walks: a
            # third of the peaks labelled k >= 1 sat nearer a stride line, e.g. user1's 22.96 Hz,
            # 0.03 Hz from 13.5 c and labelled 14)
            if _stride_line_of(frequency_hz, pacing, c, kmax, half_width_hz,
                               nearer_than_hz=abs(frequency_hz - k * c)):
                return 0
            return k
    # an observed harmonic may sit off the ideal comb (pacing drift): check those directly,
    # if it is near enough to k f_p to be that harmonic at all (a bridge mode's ripple
    # 1.45 % off 7 f_p, accepted by the comb's tolerance, used to blank mode 2 beside it)
    for kk, fk, _ in pacing.harmonics:
        if (abs(frequency_hz - fk) <= half_width_hz
                and abs(fk - kk * fp) <= max(half_width_hz, wander_half_width_hz(pacing, kk))):
            return kk
    # k = 0 marks a stride line (an odd multiple of f_p / 2), see find_stride_pacing
    if any(abs(frequency_hz - f) <= half_width_hz for f in pacing.stride_lines_hz):
        return 0
    if pacing.stride_lines_hz:
        # a phone on the leg: every odd multiple of f_p / 2 within the comb, widened likewise
        c = pacing.wander_centre_hz if (w > 0 and pacing.wander_centre_hz) else fp
        # (the stride rate itself, m = 1/2, too: measured on 80 real walks over a simulated
        # bridge, 11 of their 112 false modes sat there in records whose stride lines were seen)
        if _stride_line_of(frequency_hz, pacing, c, kmax, half_width_hz):
            return 0
    return None


def _stride_line_of(frequency_hz: float, pacing: PacingEstimate, c: float, kmax: int,
                    half_width_hz: float, nearer_than_hz: float = np.inf) -> bool:
    """Whether ``frequency_hz`` lies in the blank of the nearest odd multiple m c of ``c / 2``
    (m up to ``kmax + 1/2``; widened by m sigmas of a wandering cadence), closer to it than
    ``nearer_than_hz``; always False for a comb without stride lines."""
    if not pacing.stride_lines_hz:
        return False
    m = np.floor(frequency_hz / c) + 0.5
    off = abs(frequency_hz - m * c)
    return bool(0.5 <= m <= kmax + 0.5 and off < nearer_than_hz
                and off <= max(half_width_hz, m * pacing.wander_hz * WANDER_SIGMAS))


#: Cadence-wander blank: at least this many sigmas of line k's spread (k x wander_hz) ...
WANDER_SIGMAS = 3.0
#: ... and out to where a Gaussian cluster of the line's SNR falls below this level (dB).
WANDER_LEVEL_DB = 12.0


def wander_half_width_hz(pacing: PacingEstimate, k: int) -> float:
    """Blank half-width of line ``k`` of a wandering comb (0 for a steady one).

    The line's power spreads like the step rate's distribution, standard deviation
    ``k * wander_hz``; a line ``SNR`` dB over the floor stays above
    ``WANDER_LEVEL_DB`` out to ``sqrt(2 (SNR - level) / 4.34)`` sigmas (a Gaussian
    in dB), at least ``WANDER_SIGMAS``. Line 1 also covers the fundamental
    cluster's measured extent.
    """
    if pacing.wander_hz <= 0:
        return 0.0
    snr = max((sn for kk, _, sn in pacing.harmonics if kk == k), default=None)
    n = WANDER_SIGMAS
    if snr is not None and snr > WANDER_LEVEL_DB:
        n = max(n, float(np.sqrt(2.0 * (snr - WANDER_LEVEL_DB) / (10.0 / np.log(10.0)))))
    half = k * pacing.wander_hz * n
    return max(half, pacing.wander_extent_hz) if k == 1 else half


def _cluster_moments(spec: Spectrum, floor: np.ndarray, centre_hz: float,
                     half_hz: float) -> tuple[float, float] | None:
    """Power centroid and standard deviation (Hz) of the spectrum above the floor near ``centre_hz``."""
    f = spec.frequency_hz
    sel = np.abs(f - centre_hz) <= half_hz
    if int(sel.sum()) < 5:
        return None
    p = 2 if spec.kind == "amplitude" else 1
    wts = np.clip(spec.amplitude[sel] ** p - np.asarray(floor)[sel] ** p, 0.0, None)
    if not wts.sum() > 0:
        return None
    c = float(np.sum(wts * f[sel]) / wts.sum())
    return c, float(np.sqrt(np.sum(wts * (f[sel] - c) ** 2) / wts.sum()))


def cadence_wander_hz(spec: Spectrum, floor: np.ndarray, pacing: PacingEstimate,
                      min_excess_bins: float = 1.0) -> tuple[float, float, float]:
    """``(spread sigma per order, cluster centroid, cluster extent)`` of a wandering comb (Hz).

    ``(0, f_p, 0)`` for a steady one. The power of the fundamental's cluster
    (bins within 10 % of f_p, above the floor) has a standard deviation sigma
    around its centroid c; a steady sinusoid's Hann main lobe gives
    ``HANN_TONE_SPREAD_BINS`` (0.58 bin). When sigma exceeds that by more than ``min_excess_bins`` the step rate
    drifted during the record. Line k then spreads about k times as far; the
    spread per order is the largest sigma_excess(k) / k over the observed
    harmonics k <= 4 (a slow drift leaves the fundamental narrower than its
    instantaneous-frequency spread, the higher lines are not), and each line k
    is blanked over :func:`wander_half_width_hz`; line 1 also over the
    cluster's extent (the furthest bin 10 dB over the floor within 10 %, plus
    one resolution: the start and stop of a walk, where the step rate ramps,
    reach further out). Measured on the real rigid-ground walks (160-210 s):
    0.033-0.069 Hz per order; simulated walkers: never flagged (66 of 66).
    """
    fp = pacing.pacing_hz
    tone = HANN_TONE_SPREAD_BINS * spec.bin_spacing_hz
    m1 = _cluster_moments(spec, floor, fp, 0.1 * fp)
    if m1 is None:
        return 0.0, fp, 0.0
    c, sigma = m1
    if np.sqrt(max(sigma**2 - tone**2, 0.0)) < min_excess_bins * spec.resolution_hz:
        return 0.0, fp, 0.0
    per_order = 0.0
    for k in sorted({k for k, _, _ in pacing.harmonics if 1 <= k <= 4}):
        mk = _cluster_moments(spec, floor, k * c, min(0.1 * k, 0.3) * fp)
        if mk is not None:
            per_order = max(per_order, np.sqrt(max(mk[1] ** 2 - tone**2, 0.0)) / k)
    f = spec.frequency_hz
    sel = np.abs(f - fp) <= 0.1 * fp
    strong = spec.amplitude[sel] >= 10.0 ** (10.0 / 20.0) * np.asarray(floor)[sel]
    # plus one resolution: a peak's interpolated frequency may lie beyond its bin
    extent = (float(np.max(np.abs(f[sel][strong] - c))) + spec.resolution_hz
              if strong.any() else 0.0)
    return float(per_order), c, extent


def baseline_lines(
    baseline: Recording,
    *,
    band_hz: tuple[float, float | None] = (1.0, None),
    min_snr_db: float = 10.0,
) -> tuple[list[float], PacingEstimate | None]:
    """Spectral lines of a rigid-ground baseline record of the same pedestrian, and its pacing comb.

    Every baseline peak at least ``min_snr_db`` above its floor is pedestrian-made
    (there is no bridge under them); the caller masks those frequencies.
    """
    spec, band, floor, peaks = _prepare(baseline.longest_segment(), band_hz)
    est = find_pacing(spec, peaks, floor, band_hz=band)
    lines = [p.frequency_hz for p in peaks if p.snr_db >= min_snr_db]
    return lines, est


def with_stride_lines(
    pacing: PacingEstimate,
    peaks: list[Peak],
    resolution_hz: float,
    *,
    band_hz: tuple[float, float],
    min_first_snr_db: float = 15.0,
    min_snr_db: float = 10.0,
    min_more: int = 2,
    max_multiple: int = 7,
) -> PacingEstimate:
    """``pacing`` with the stride lines (odd multiples of f_p / 2) the record shows, if it shows several.

    A phone on the leg (a trouser pocket) moves once per stride as well as once
    per step, so beside the step comb k f_p it records lines at (2j + 1) f_p / 2.
    Measured on the real Samsung front-pocket record with a simulated bridge
    added: 1.5, 2.5, 3.5 and 4.5 f_p at 23, 13, 15 and 13 dB, which became
    "bridge" peaks once the step lines were regressed out. Required: one of the stride
    rate 0.5 f_p and its odd multiples 1.5 ... ``max_multiple - 0.5`` f_p at
    ``min_first_snr_db`` and at least ``min_more`` more of them at ``min_snr_db`` (an arm
    or a leg swings once per stride: the stride rate itself is a line; until 2026-12-15
    the 1.5 f_p line had to be the strong one and 0.5 f_p did not count), each within
    1.5 bins, or within m sigmas of a wandering cadence (``pacing.wander_hz``:
    line m spreads m times as far as the step rate; measured on the Samsung
    front-pocket walk, 3.5 f_p lay 0.017 Hz = 3 bins off the ideal comb), at most
    1.5 % of the line's frequency; the nearest candidate is taken. A
    bridge mode on three odd half-multiples at once is implausible; the
    simulator's walkers show none. All odd multiples found are returned.
    """
    if pacing.stride_lines_hz:
        return pacing
    w = pacing.wander_hz
    fp = pacing.wander_centre_hz if (w > 0 and pacing.wander_centre_hz) else pacing.pacing_hz

    def line(m: float, snr_db: float) -> float | None:
        f = m * fp
        if not band_hz[0] <= f <= band_hz[1]:
            return None
        # a wandering cadence (pacing.wander_hz) spreads line m over m sigmas, but never
        # beyond the comb's own 1.5 % (a bridge mode 1.6 % off 3.5 f_p is no stride line);
        # of several candidates the nearest is the line
        tol = max(1.5 * resolution_hz, min(m * w, 0.015 * f))
        pk = peak_near(peaks, f, tol, min_snr_db=snr_db, nearest=True)
        return None if pk is None else pk.frequency_hz

    multiples = [j + 0.5 for j in range(max_multiple)]
    strong = [f for m in multiples if (f := line(m, min_first_snr_db)) is not None]
    if not strong:
        return pacing
    found = [f for m in multiples if (f := line(m, min_snr_db)) is not None]
    if len(found) < min_more + 1:
        return pacing
    first, more = strong[0], [f for f in found if f != strong[0]]
    from dataclasses import replace

    return replace(pacing, stride_lines_hz=(first, *more))
