"""``identify()``: a pedestrian's vertical acceleration in, the footbridge's frequencies out.

Pipeline, numbered as the steps of docs/identification.md ("Method"), which the comments
below cite ("step 5c", "step 9"):

1. Hann amplitude spectrum of the longest continuous segment (paper §3.2), without an
   exactly still start or end (:func:`_without_silent_ends`); for a standing, jumping or
   deck record, its longest still part.
2. Running-median noise floor over 2 Hz; for a fixed sensor's record (declared standing,
   jumping or deck, or blind with neither a gait comb from step 4 nor a speed:
   :func:`_fixed_sensor`) steps 2-3 are redone on it widened with the frequency
   (:func:`_step_floor`). Every local maximum in the band >= 6 dB above it is a peak.
3. Sub-bin frequency by log-parabolic interpolation, with an uncertainty.
4. Pacing comb (walkers, repeated jumps): f_p and its harmonics are labelled ``pacing``
   within +-max(0.12 Hz, 2.5 bins).
5. A rigid-ground baseline of the same pedestrian masks its lines too (paper §3.4).
   5b. The observed pacing lines are regressed out of the record
   (:mod:`pedsense.signal.harmonics`) and the peak search runs again on the residual, so a
   mode beside a harmonic survives. 5c. A walker's mode inside a pacing blank is read from
   the line's build-up over the crossing (:mod:`pedsense.signal.resonance`).
6. Moving sensor: camel-hump pairs f_n -+ n v/(2L) are labelled ``hump``; each is a
   bridge mode, centred by a split single-mode fit around its midpoint (:func:`_hump_fit`).
7. A broad peak at the pedestrian's own body frequency is labelled ``pedestrian``.
8. Ripples in the skirt of a stronger peak stay ``unknown`` (:func:`skirt_peaks`).
9. Remaining peaks at least ``min_bridge_snr_db`` above the floor are ``bridge``; the rest
   ``unknown``. A bridge peak wider than a Hann tone (random response) takes its frequency
   from a single-mode response fit, which also absorbs the weaker candidates inside its
   bandwidth (:func:`interpolate.fit_mode`). Each mode carries its noise p-value
   (:func:`peaks.false_alarm_probability`; a hump pair's,
   :func:`humps.pair_false_alarm_probability`).
10. With pedestrian mass, fixed position (or a walker's pacing), span and bridge mass per
    length, the empty-bridge frequencies are estimated (:mod:`pedsense.signal.added_mass`).

Hints (activity, speed, span, mass, position) are optional and default to the
recording's metadata; without any, identification runs blind.

:func:`identify` reads as this pipeline: it checks the hints (:func:`_read_hints`), then calls
one private function per step, each defined after it in the order they run, which is not
quite the numbering: step 1 :func:`_analysed_record`; steps 2-3 (:func:`peaks.noise_floor`,
:func:`peaks.find_peaks`, called directly); step 4 :func:`_pacing_comb`; step 5 :func:`_baseline_mask`; step 4's
own-gait test and the pacing labels :func:`_own_gait`, :func:`_pacing_labels`; step 5b
:func:`_regress_pacing_lines`; step 7 :func:`_pedestrian_labels`; the bridge threshold
:func:`_bridge_threshold`; step 6 :func:`_hump_pairs`; steps 8-9 :func:`_bridge_modes`,
:func:`_one_report_each`, :func:`_labelled_peaks`; step 5c :func:`_resonant_modes` (it skips
the lines whose blank holds a mode already found); the p-values :func:`_with_noise_p_values`;
step 10 :func:`_empty_bridge`. Each step returns its results and its notes, which identify()
keeps in that order. The functions above identify() are the steps' shared helpers.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from pedsense.errors import InputError, Message, Parameter
from pedsense.model.limits import (
    MASS_PER_LENGTH_RANGE_KGM,
    PEDESTRIAN_MASS_RANGE_KG,
    SPAN_RANGE_M,
    SPEED_RANGE_MPS,
    check_range,
)
from pedsense.recordings.motion import MIN_STILL_S, STILL_RMS_MPS2, motion_summary
from pedsense.recordings.recording import ACTIVITIES, Recording
from pedsense.signal.added_mass import (
    CROSSING_PHI_SQUARED,
    PERSON_MASS_RANGE_KG,
    PERSON_POSITION_RANGE,
    TYPICAL_BODY_MASS_KG,
    body_power_gain,
    empty_bridge_frequency_hz,
    natural_frequency_hz,
    prior_empty_bridge_frequency_hz,
    standing_pedestrian,
    transmissibility,
    uniform_modal_mass_kg,
    walking_pedestrian,
)
from pedsense.signal.gait_noise import (
    GAIT_MOTION_BESIDE_LINE_RMS_MPS2,
    gait_p_value,
    motion_beside_line_rms,
)
from pedsense.signal.harmonics import DEFAULT_ENVELOPE_TERMS, remove_lines
from pedsense.signal.humps import find_hump_pairs, pair_false_alarm_probability
from pedsense.signal.interpolate import excess_spread_bins, fit_mode
from pedsense.signal.pacing import (
    OPEN_COMB_TOP_HZ,
    WANDER_SIGMAS,
    PacingEstimate,
    baseline_lines,
    blank_half_width_hz,
    cadence_wander_hz,
    find_pacing,
    find_stride_pacing,
    harmonic_of,
    with_stride_lines,
)
from pedsense.signal.peaks import (
    FLOOR_RELATIVE_WINDOW,
    false_alarm_probability,
    find_peaks,
    noise_floor,
    resolve_band,
    skirt_peaks,
    widened_share,
)
from pedsense.signal.resonance import fit_resonant_line
from pedsense.signal.spectrum import spectrum
from pedsense.signal.types import BridgeMode, Identification, Peak, Spectrum

#: What the notes tell the caller to set or use, in the library's words
#: (:class:`pedsense.errors.Message`: ``activity=``, ``Recording.window(start_s, end_s)``, the
#: crowd layer's functions); a caller with its own names for them, the CLI's flags and
#: commands, words the notes its way.
_ACTIVITY = Parameter("activity")
_WINDOW = Parameter("window", text="Recording.window(start_s, end_s)")
_CROWD = Parameter("crowd", text="pedsense.crowd.ingest_paths, bridge_status")

#: A residual peak within this many bins of a regressed-out pacing line, and more than
#: ``REMNANT_BELOW_DB`` under it, is a remnant of the line, not a mode.
REMNANT_BINS = 3.5
REMNANT_BELOW_DB = 30.0
#: In a fixed sensor's record (standing, jumping, deck) a gait comb is someone else's, or a jump
#: train's: the mode fit ignores the bins within this many blank half-widths of each of its
#: lines, whose skirts survive the regression and pull the fitted centre towards the line
#: (measured on validate's standing cases with a random walker added, told "standing": within
#: 1 % of the coupled f_b1 49 % -> 54 % of 80 records on seed 5, where 3 was chosen, and
#: 39 % -> 48 % of 100 on seed 6; on walkers' own records it lowered validate's walking
#: rate by 3 points, so they keep every bin).
FOREIGN_LINE_EXCLUDE_BLANKS = 3.0
#: Activities whose sensor stays at one point of the span.
FIXED_SENSOR = ("standing", "jumping", "deck")
#: Without speed and span, a walking record is taken as one crossing (split unit 1/T) only up
#: to this length: footbridge crossings of 15-60 m at 0.8-3.5 m/s take at most about 75 s.
MAX_BLIND_CROSSING_S = 90.0
#: Bins in the band up to which ``min_bridge_snr_db`` applies as given (45 s at 100 Hz).
FALSE_ALARM_REFERENCE_BINS = 2000
#: Largest least-squares design (samples x basis columns) for pacing-line removal: 8e6 cells
#: are 64 MB; a 60 s 400 Hz crossing with 8 lines needs 1.9e6. The envelope basis describes
#: one crossing anyway, not an hour of walking.
MAX_LINE_REMOVAL_CELLS = 8_000_000
#: Bins either side of a regressed-out pacing line that the regression empties; the residual's
#: noise floor leaves them out (:func:`peaks.noise_floor` ``ignore``).
LINE_EMPTIED_BINS = DEFAULT_ENVELOPE_TERMS / 2 + 0.5  # the envelope basis spans +-J/(2T)
#: Pacing lines spreading more than this (bins, beyond a Hann tone) are not regressed out.
MAX_LINE_SPREAD_BINS = 0.8
#: A walker's narrow pacing line holds a bridge mode (step 5c, :mod:`pedsense.signal.resonance`)
#: when a tone plus a crossing-modulated mode fits it this much better than the tone alone ...
RESONANCE_GAIN_DB = 20.0
#: ... with the fitted mode within this many bins of the line (a line far from every mode is
#: fitted best at the grid's edge, where the modal response is quasi-static).
RESONANCE_MAX_OFFSET_BINS = 1.0
#: ... and no other clearly identified mode (``RESONANCE_ISOLATION_SNR_DB``) within this
#: fraction of it: a span's bending modes lie far apart (4x on a simply supported one), and
#: a record that is not exactly one crossing (examples/two-pedestrians.toml: 2 s before the
#: walker enters) can read the line's quasi-static modulation as a mode beside the real one
#: (step 5c). Weaker neighbours (10-15 dB, mostly chance peaks) do not count: in crowd
#: records they vetoed 22 true resonant modes in 500 N = 20 trials.
RESONANCE_ISOLATION_REL = 0.25
RESONANCE_ISOLATION_SNR_DB = 20.0
#: One sigma of a resonant line's mode, as a multiple of hypot(1/T, xi f) with the fit's
#: damping: the resolution or the mode's half-bandwidth, whichever is wider (step 5c).
RESONANCE_UNCERTAINTY_SCALE = 0.4
#: Chance per pacing line tried that a line with no mode in its blank passes the resonance
#: rule (step 5c), the resonant-line mode's noise p-value per line: 1 of 1 885 such lines of
#: dev validation walks did. One event: the rate's one-sided 95 % upper bound is 4.7 times it.
RESONANCE_FALSE_RATE = 1.0 / 1885
#: Lowest pacing harmonic tried: at the fundamental, below the walking body's own resonance,
#: the fit sat below f_b1 in 6 of the 7 validation walks where it fired, 2-5 % in 5 (step 5c).
RESONANCE_MIN_HARMONIC = 2
#: A hump pair's split fit narrower than this (bins) is a steady tone: its midpoint is kept.
TONE_PAIR_BANDWIDTH_BINS = 0.1
#: Two mode estimates of one record closer than this (bins) are one mode (unresolvable anyway
#: under the Hann window's +-2-bin main lobe): the preferred one is kept.
DUPLICATE_MODE_BINS = 1.5
#: Two modes of a walker's record closer than this (relative) get a note: a moving sensor can
#: show one mode twice (two hump pairs, a pair and a fitted cluster, a ripple beyond the
#: pair's reach), 4-7 bins apart on 7 of 200 simulated walks; both stay reported, as a real
#: bridge may have close modes (bending and torsion).
CLOSE_MODES_REL = 0.03
#: The weaker hump of a pair must stand this much above the peak threshold (min_peak_snr_db).
HUMP_WEAKER_EXTRA_DB = 2.0


def _hint(value: Any, metadata: dict[str, Any], key: str,
          taken: list[Parameter] | None = None) -> Any:
    """``value``, or when it is None the recording's metadata value for ``key`` (appended to
    ``taken`` as the parameter it stands for, ``span_m=33.0``: a caller words it its way)."""
    if value is not None:
        return value
    v = metadata.get(key)
    if v is not None and taken is not None:
        # a plain number (a numpy float's repr is np.float64(33.0))
        taken.append(Parameter(key, float(v) if isinstance(v, float) else v))
    return v


def _in_range(name: str, value: Any, limits: tuple[float, float], unit: str) -> float | None:
    """A hint within its plausible range (:mod:`pedsense.model.limits`), ``None`` kept."""
    return None if value is None else check_range(name, value, limits, unit)


def _bin_of(spec: Spectrum, peak: Peak) -> int:
    """Index of the spectrum bin a peak was found at."""
    return int(np.argmin(np.abs(spec.frequency_hz - peak.bin_frequency_hz)))


def _half_power_width_hz(spec, peak: Peak) -> float:
    f, a = spec.frequency_hz, spec.amplitude
    k = _bin_of(spec, peak)
    level = a[k] / np.sqrt(2.0) if spec.kind == "amplitude" else a[k] / 2.0
    i = k
    while i > 0 and a[i - 1] >= level:
        i -= 1
    j = k
    while j < a.size - 1 and a[j + 1] >= level:
        j += 1
    return float(f[j] - f[i] + spec.bin_spacing_hz)


def _pacing_lines(spec: Spectrum, peaks: list[Peak], labels: dict[int, tuple[str, int | None]],
                  pacing: PacingEstimate, duration_s: float) -> list[tuple[float, float]]:
    """``(frequency, amplitude)`` of the narrow observed pacing lines: k f_p where the peak sits on
    the comb, else the peak's own frequency.

    Only lines within ``MAX_LINE_SPREAD_BINS`` of a Hann tone's spread are
    returned: a crossing's modulation spreads a simulated walker's lines by
    0.45-0.7 bin, while a real gait's cadence wanders and spreads its higher
    harmonics by 0.9-2.9 bins (the four Oxford records), which a slowly
    modulated sinusoid cannot remove; those keep the blank.

    Lines closer together than the envelope resolution of
    :func:`remove_lines` are merged (the stronger one's frequency is kept).
    """
    found: list[tuple[float, float]] = []
    for i, (lab, k) in labels.items():
        if lab != "pacing":
            continue
        if excess_spread_bins(spec, _bin_of(spec, peaks[i])) > MAX_LINE_SPREAD_BINS:
            continue  # a broad line (a real gait's wandering cadence): keep the blank
        f = peaks[i].frequency_hz
        if k and abs(f - k * pacing.pacing_hz) <= 0.5 * spec.resolution_hz:
            f = k * pacing.pacing_hz
        found.append((f, peaks[i].amplitude))
    found.sort()
    min_sep = (DEFAULT_ENVELOPE_TERMS + 1.5) / duration_s
    out: list[tuple[float, float]] = []
    for f, a in found:
        if out and f - out[-1][0] < min_sep:
            if a > out[-1][1]:
                out[-1] = (f, a)
            continue
        out.append((f, a))
    return out


def band_bins(spec: Spectrum, band: tuple[float, float]) -> float:
    """Independent bins in ``band``: its bins times the bin spacing over the resolution 1/T."""
    f = spec.frequency_hz
    return float(np.count_nonzero((f >= band[0]) & (f <= band[1])) * spec.bin_spacing_hz
                 / spec.resolution_hz)


def false_alarm_snr_db(spec: Spectrum, band: tuple[float, float], base_db: float) -> float:
    """``base_db`` raised so that a longer record does not report more noise peaks than a short one.

    ``base_db`` (12 dB by default) is calibrated on records of up to
    :data:`FALSE_ALARM_REFERENCE_BINS` bins in the band (white noise, 22 s at
    100 Hz, 968 bins: 0.15-0.20 peaks per record pass 12 dB). Noise-only
    amplitude ordinates are Rayleigh: the level exceeded once in n bins is
    k = sqrt(2 ln n) / 1.18 times the running median, so for n bins the
    threshold rises by 20 log10(k(n) / k(n_ref)). Measured on white noise
    (300 s at 200 Hz, 26 700 bins, 20 seeds): 1.5 peaks per record pass 12 dB,
    0.35 pass 13 dB, 0.05 pass 14 dB; this rule asks 13.3 dB.
    """
    n = band_bins(spec, band)
    if n <= FALSE_ALARM_REFERENCE_BINS:
        return float(base_db)
    return float(base_db + 10.0 * np.log10(np.log(n) / np.log(FALSE_ALARM_REFERENCE_BINS)))


#: A pacing line this strong (m/s^2, Hann amplitude) is the walker's own gait motion: real
#: rigid-ground walks of the Oxford recordings put 1.4-6.3 m/s^2 (median 2.8) into their
#: strongest pacing line in 77 of 80 22 s crossings (95 % at 1.5 or more); a simulated
#: walker's phone, which feels only the bridge's response, 0.045 m/s^2 (median of 100 random
#: walks; 99th percentile 0.52, the largest 1.28, a resonant walker on a light span).
GAIT_MOTION_MPS2 = 1.5
#: ... or a walker's record this energetic (RMS, m/s^2): the line's amplitude falls with the
#: record's length where the cadence wanders, its RMS does not. The 80 real crossings read
#: 1.48-8.75 m/s^2 RMS (median 2.8), the four whole Oxford walks 1.67-5.18; 150 simulated
#: walkers a median of 0.032 (99th percentile 0.80, the largest 1.13).
GAIT_RMS_MPS2 = 1.4
#: At a gait's level a comb without its 2 f_p line passes with f_p and this many lines k >= 3
#: (:func:`pacing.find_pacing`'s ``lines_without_second``).
GAIT_LINES_WITHOUT_SECOND = 3
#: A leading or trailing run of samples this small against the record's largest is no signal
#: (round-off: the simulator's walker off the span reads ~1e-19 m/s^2); trimmed when it lasts
#: at least SILENT_MIN_SAMPLES samples.
SILENT_REL = 1e-9
SILENT_MIN_SAMPLES = 10


def _without_silent_ends(rec: Recording) -> tuple[Recording, float, float]:
    """``rec`` without its exactly still start and end, and how long (s) each was.

    A walker who enters the span 2 s into a shared record (``examples/two-pedestrians.toml``)
    has a phone that reads zero until then: kept in, those seconds stretch the crossing the
    camel humps and the resonance model assume (T) and the pacing lines' envelope. Measured on
    that example over ambient seeds 0-9: with them, f_b1 more than 1 % from the coupled value
    on 5 seeds (-1.1 to +2.6 %) and 6 higher modes more than 1 % from every FE mode; without,
    f_b1 within 0.9 % on all 10 and 2 such modes. A real sensor is never this still (its own
    noise), so real records are untouched.
    """
    a = rec.acceleration_mps2
    if a.size == 0:
        return rec, 0.0, 0.0
    peak = float(np.max(np.abs(a)))
    if not np.isfinite(peak) or peak == 0.0:
        return rec, 0.0, 0.0
    live = np.flatnonzero(np.abs(a) > SILENT_REL * peak)
    lo, hi = int(live[0]), int(live[-1]) + 1
    lo = lo if lo >= SILENT_MIN_SAMPLES else 0
    hi = hi if a.size - hi >= SILENT_MIN_SAMPLES else a.size
    if lo == 0 and hi == a.size or hi - lo < 2:
        return rec, 0.0, 0.0
    dt = 1.0 / rec.sample_rate_hz
    lead = lo * dt
    trail = (a.size - hi) * dt
    return replace(rec, time_s=rec.time_s[lo:hi], acceleration_mps2=a[lo:hi]), lead, trail


def _still_part(rec: Recording, activity: str | None, notes: list[str]) -> Recording:
    """A standing or jumping person's, or a deck sensor's, record without the seconds the
    phone moved.

    Such a record usually starts while its carrier walks onto the span and ends as they walk
    off (:mod:`pedsense.recordings.motion`): the gait's lines would be read as a walker's, or
    as bridge modes. The longest still part (at least ``motion.MIN_STILL_S``) is analysed,
    with a note. For a jumper that is the bridge's free vibration after the jumps where the
    jumps move the phone (a phone on a jumping body does, by several m/s^2), else the
    jumping itself (the paper's model: the phone feels the deck). A blind record with a still
    part and gait-level motion (1 s RMS of :data:`GAIT_RMS_MPS2` or more) only gets a note
    saying how to analyse the still part.
    """
    motion = motion_summary(rec)
    if motion.moving_s == 0.0:
        return rec
    moved = (f"the phone moved (1 s RMS {STILL_RMS_MPS2:g} m/s^2 or more) for "
             f"{motion.moving_s:.0f} s of {motion.duration_s:.0f} s")
    if activity in ("standing", "deck", "jumping"):
        if motion.still is None:
            notes.append(Message(
                f"{moved} and stood still for no {MIN_STILL_S:g} s at a stretch: the spectrum holds "
                "that motion (check ", _ACTIVITY, ", or choose the still part with ", _WINDOW, ")"))
            return rec
        a, b = motion.still
        why = ("walking on or off the span, or the jumps themselves"
               if activity == "jumping" else "walking on or off the span")
        notes.append(Message(f"analysed the still part {a:.1f}-{b:.1f} s: {moved} ({why}; ",
                             _WINDOW, " chooses another part)"))
        return rec.window(a, b)
    if (activity is None and motion.mixed and motion.moving_s >= 3.0
            and motion.peak_rms_mps2 >= GAIT_RMS_MPS2):
        a, b = motion.still
        notes.append(Message(f"the phone was still from {a:.1f} to {b:.1f} s and moved for "
                             f"{motion.moving_s:.0f} s of {motion.duration_s:.0f} s: if it was "
                             "held by someone standing on the span then, ",
                             Parameter("activity", "standing"), " analyses that part alone"))
    return rec


def _stationary(rec: Recording, blocks: int = 8, max_ratio: float = 3.0) -> bool:
    """Whether the record's level is steady enough for a rectangular-window periodogram.

    The RMS of ``blocks`` equal blocks, largest over median, stays below
    ``max_ratio`` for ambient response and a walker's crossing; a jump's free
    decay (one large transient) exceeds it, and there the Hann taper's low
    leakage matters more than independent ordinates.
    """
    x = np.asarray(rec.acceleration_mps2, float)
    n = x.size // blocks
    if n < 8:
        return False
    r = np.sqrt(np.mean((x[: n * blocks] - x.mean()).reshape(blocks, n) ** 2, axis=1))
    med = float(np.median(r))
    return bool(med > 0 and float(np.max(r)) / med < max_ratio)


#: The walker's body filter is applied to modes above this multiple of the body frequency.
BODY_GAIN_ABOVE_RESONANCE = 1.5


def _body_gain(activity: str | None, mass: float | None, pacing: Any):
    """``(|H(f)|^2, lowest frequency to apply it)`` of a walker's body (paper Eq. 3), or None.

    Only walkers: their light body model barely couples to the bridge, so the phone
    sees the bridge's mode through the body as through a filter. A standing body is
    part of the coupled mode (1.1-1.25x its mass below 6 Hz); treating it as a filter
    lowered hinted standing success from 93 to 90 % (seed 1) and 92 to 90 % (seed 11).
    """
    if pacing is None or activity not in (None, "walking"):
        return None
    try:
        m, c, k = walking_pedestrian(mass if mass is not None else TYPICAL_BODY_MASS_KG,
                                     pacing.pacing_hz)
    except InputError:
        return None
    gain = body_power_gain(m, c, k)
    # near and below the body's own resonance its slope depends on the (unknown) mass and
    # the filter picture fails; well above it the slope is -2.3 ... -2.6 whatever the mass
    f_body = natural_frequency_hz(m, k)
    return gain, BODY_GAIN_ABOVE_RESONANCE * f_body


#: Below a bridge mode at least this much stronger (dB) ...
BODY_RIPPLE_BELOW_DB = 6.0
#: ... a candidate with less than this margin over the bridge threshold (dB) is a ripple.
BODY_RIPPLE_MARGIN_DB = 2.0
#: The stronger mode is looked for up to this frequency (Hz): sqrt(2) times the standing body's
#: natural frequency (paper Eq. 1, mass-free: 5.74 Hz), where a base-driven body's
#: transmissibility falls through 1 whatever its damping; above it the body no longer
#: amplifies the deck's motion.
_M, _, _K = standing_pedestrian(TYPICAL_BODY_MASS_KG)
BODY_RIPPLE_TOP_HZ = float(np.sqrt(2.0) * natural_frequency_hz(_M, _K))
del _M, _K


def _body_mode_ripples(peaks: list[Peak], mode_of: dict[int, BridgeMode],
                       bridge_snr_db: float) -> list[int]:
    """Weak candidates below a much stronger mode in a record without a gait comb.

    A person standing or jumping adds a heavily damped coupled mode of their own
    (zeta ~ 0.7, below f_b1 when f_b1 lies above the body's 5.7 Hz); its broad
    response carries random ripples that pass the bridge threshold now and then.
    Measured blind on 500 standing/jumping validation records (seeds 1 and
    2026): 10 reported a lowest mode more than 3 % below the coupled f_b1; 5 of
    them were under 14 dB and 7-13 dB below the record's strongest mode, a
    combination none of the 487 true lowest modes showed.

    The stronger mode stands for f_b1, so it is the strongest mode in the body's own band
    (up to :data:`BODY_RIPPLE_TOP_HZ`, where the body's transmissibility falls through 1):
    with the widened noise floor of step 2 a damped mode 2 at 4 f_b1 often reads 20-27 dB,
    and as the record's strongest mode it made a true 13-14 dB f_b1 below it a "ripple" (4 of
    2 100 dev validation records, seeds 1, 11, 5, 6, 21, 31, 41).
    """
    if len(mode_of) < 2:
        return []
    in_band = [i for i in mode_of if peaks[i].frequency_hz <= BODY_RIPPLE_TOP_HZ]
    if not in_band:
        return []
    top = max(in_band, key=lambda i: peaks[i].snr)
    top_f, top_db = peaks[top].frequency_hz, peaks[top].snr_db
    return [i for i in mode_of
            if peaks[i].frequency_hz < top_f
            and peaks[i].snr_db < bridge_snr_db + BODY_RIPPLE_MARGIN_DB
            and top_db - peaks[i].snr_db > BODY_RIPPLE_BELOW_DB]


#: A hump pair of order n is confirmed by a lower single-peak mode m within this fraction
#: of where a simply supported span puts it, (m / n)^2 times the pair's midpoint.
PAIR_ORDER_TOLERANCE = 0.2


def _pair_order_consistent(pair: Any, single_modes_hz: list[float]) -> bool:
    """Whether the single-peak modes below a hump pair agree with its order.

    A pair's split n v / L says it is mode n, and the camel-hump picture is that
    of sine mode shapes, whose frequencies go as n^2: mode m < n lies near
    (m / n)^2 times the pair's midpoint. Where single-peak modes exist below the
    pair, one of them must be there. Measured: two noise peaks of 11.6 and 8.2 dB
    (the single-peak threshold is 12 dB) paired into a "mode" at 43.6 Hz on a
    simulated walk over the paper's bridge, and such pairs piled up into false
    crowd modes at 31-44 Hz; on 200 validation walks the rule cut modes more than
    3 % from every FE mode from 58 to 39 and lost 3 of 193 true ones. With no
    single-peak mode below it, the pair is left alone.
    """
    n = pair.order or 2
    below = [f for f in single_modes_hz if f < pair.midpoint_hz]
    if n < 2 or not below:
        return True
    return any(abs(f / (pair.midpoint_hz * (m / n) ** 2) - 1.0) <= PAIR_ORDER_TOLERANCE
               for f in below for m in range(1, n))


def _gain_at(gain, f_hz: float):
    """The body filter |H|^2 of ``gain = (|H|^2, lowest frequency)`` (:func:`_body_gain`) for a
    mode at ``f_hz``: ``None`` without a gain or below its lowest frequency."""
    return gain[0] if gain is not None and f_hz > gain[1] else None


def _hump_fit(pair: Any, fit_spec: Spectrum, gain=None
              ) -> tuple[BridgeMode, tuple[float, ...], float]:
    """A camel-hump pair's mode: a split single-mode fit around its midpoint, else the midpoint;
    with the fit's two lines f +- n s1 / 2 and its half-bandwidth (``()`` and 0 where the
    midpoint is kept).

    The fit (:func:`interpolate.fit_mode` with ``split_hz = n s1 / 2``, the pair's order n and
    split unit s1) models both humps as one response seen through the moving sensor's
    ``sin(n pi v t / L)``, so it uses every bin of the pair and its skirts: the two top
    ripples of a damped mode's humps wander by more than their own interpolation
    uncertainty. Measured on 98 hump pairs of dev validation walks (seeds 1, 11, 5, 6, 21,
    mode >= 2, within 2 % of an FE mode): median |error| 1.24 -> 0.77 bins, within 0.5 %
    65 -> 86 %, within +-1.96 u 48 -> 87 %; held out (seeds 2026, 4242; 59 pairs): 1.73 ->
    0.53 bins, 60 -> 83 %, 45 -> 90 %. A fit narrower than :data:`TONE_PAIR_BANDWIDTH_BINS` is
    a steady tone, whose two lines interfere coherently where the model adds powers (a pure
    tone's fit sat 0.27 bin off, its midpoint within 0.1 bin): the midpoint is kept. ``gain``
    is the walker's body filter (:func:`_body_gain`), applied as in :func:`_bridge_peaks`.
    """
    mid, unc = pair.midpoint_hz, pair.uncertainty_hz
    freq = mid
    split = 0.5 * (pair.order or 2) * pair.split_unit_hz
    lines: tuple[float, ...] = ()
    half_bandwidth = 0.0
    if split > 0:
        k = int(np.argmin(np.abs(fit_spec.frequency_hz - mid)))
        fit = fit_mode(fit_spec, k, gain=_gain_at(gain, mid), split_hz=split)
        if fit is not None and fit.half_bandwidth_hz >= TONE_PAIR_BANDWIDTH_BINS * fit_spec.resolution_hz:
            freq, unc = fit.frequency_hz, max(fit.uncertainty_hz, unc)
            lines, half_bandwidth = (freq - split, freq + split), fit.half_bandwidth_hz
    mode = BridgeMode(freq, unc, min(pair.left.snr, pair.right.snr), "hump-pair",
                      bin_frequency_hz=0.5 * (pair.left.bin_frequency_hz
                                              + pair.right.bin_frequency_hz))
    return mode, lines, half_bandwidth


def _inside_pair_responses(peaks: list[Peak], mode_of: dict[int, BridgeMode],
                           pair_fits: list[tuple[Any, tuple[BridgeMode, tuple[float, ...], float]]],
                           res: float) -> set[int]:
    """The single-peak modes whose peak lies inside a fitted hump pair's response: within
    max(2 half-bandwidths, 3 bins) of either of the split fit's lines f +- n s1 / 2 and weaker
    than the pair's stronger hump.

    A fitted cluster absorbs the weaker candidates inside its bandwidth (:func:`_bridge_peaks`);
    a pair is fitted later, so a third ripple of its mode beside it was reported as a mode of
    its own, 3 bins or more from the pair and so beyond the one-report rule's 1.5 bins
    (:func:`_one_report_per_mode`). Measured: f_b2 14.385 (pair) and 14.515 Hz (a 19.6 dB
    ripple 3.03 bins away, +1.0 % off) on a newcomer's paper-bridge walk; on 200 simulated walks
    over the paper's bridge (0.2-1 % damping) it took 18 single modes, 16 of which the
    one-report rule dropped anyway; the other 2 had been reported, 1.3 % below and 1.8 % above
    f_b2 beside a pair within 0.21 % of it, and no mode within 1 % of an FE mode was lost; on
    validate's 750 dev cases (seeds 1, 11, 5, 6, 21) it changed no reported mode. A pair fitted
    as a tone (or not at all) absorbs nothing.
    """
    out: set[int] = set()
    for h, (_, lines, half_bandwidth) in pair_fits:
        reach = max(2.0 * half_bandwidth, 3.0 * res)
        for i in mode_of:
            if peaks[i].snr < max(h.left.snr, h.right.snr) and any(
                    abs(peaks[i].frequency_hz - f) <= reach for f in lines):
                out.add(i)
    return out


def _one_report_per_mode(mode_of: dict[int, BridgeMode], pairs: list[tuple[Any, BridgeMode]],
                         res: float) -> tuple[dict[int, BridgeMode], list[tuple[Any, BridgeMode]]]:
    """Drop mode estimates within :data:`DUPLICATE_MODE_BINS` of a preferred one.

    A damped mode's cluster holds more ripples than the two a hump pair takes: another of
    them, fitted on its own, or a second pair, can converge on the mode already reported
    (measured: 25 of 730 dev and held-out validation walks reported two modes within one
    bin, 0.0-0.8 bin apart; 3 of 860 standing or jumping records). Hump pairs come first
    (stronger weaker hump first: the split model is the moving sensor's), then the single
    modes by SNR. Returns the kept single modes and the kept ``(pair, mode)``.
    """
    order: list[tuple[str, Any, BridgeMode]] = (
        [("pair", hp, m_) for hp, m_ in sorted(pairs, key=lambda t: -t[1].snr)]
        + [("single", i, m_) for i, m_ in sorted(mode_of.items(), key=lambda t: -t[1].snr)])
    kept: list[float] = []
    singles: dict[int, BridgeMode] = {}
    kept_pairs: list[tuple[Any, BridgeMode]] = []
    for kind, key, m_ in order:
        if any(abs(m_.frequency_hz - f) <= DUPLICATE_MODE_BINS * res for f in kept):
            continue
        kept.append(m_.frequency_hz)
        if kind == "pair":
            kept_pairs.append((key, m_))
        else:
            singles[key] = m_
    kept_pairs.sort(key=lambda t: t[1].frequency_hz)
    return singles, kept_pairs


def _k_ranges(ks: list[int]) -> str:
    """``[1, 2, 3, 5, 7]`` as ``"1-3, 5, 7"``."""
    runs: list[list[int]] = []
    for k in sorted(set(ks)):
        if runs and k == runs[-1][-1] + 1:
            runs[-1].append(k)
        else:
            runs.append([k])
    return ", ".join(str(r[0]) if len(r) == 1 else f"{r[0]}-{r[-1]}" for r in runs)


def _pacing_note(pacing: PacingEstimate, stride_seen_hz: tuple[float, ...],
                 labels: dict[int, tuple[str, int | None]], half: float) -> str:
    """The pacing comb in one note: the lines it was found from, and the harmonics k whose
    peaks were labelled ``pacing`` (those the table shows: with an open-ended comb or a
    wandering cadence they reach well past the lines found)."""
    found = f"harmonic{'s' if len(pacing.harmonics) > 1 else ''} " + ", ".join(
        str(k) for k, _, _ in pacing.harmonics)
    if stride_seen_hz:
        found += " and stride lines at " + ", ".join(f"{f:.3f}" for f in stride_seen_hz) + " Hz"
    ks = [k for lab, k in labels.values() if lab == "pacing" and k is not None]
    harmonics = [k for k in ks if k >= 1]
    parts = []
    if harmonics:
        parts.append(f"harmonics k = {_k_ranges(harmonics)}"
                     + (f" (open-ended: every k f_p up to {OPEN_COMB_TOP_HZ:g} Hz)"
                        if pacing.open_ended else ""))
    if 0 in ks:
        parts.append("stride lines (k = 0: odd multiples of f_p/2)")
    if any(lab == "pacing" and k is None for lab, k in labels.values()):
        parts.append("baseline lines")
    labelled = ("peaks labelled pacing: " + " and ".join(parts)) if parts else \
        "no peak labelled pacing"
    wider = ", wider where the cadence wanders (note above)" if pacing.wander_hz > 0 else ""
    return (f"pacing {pacing.pacing_hz:.3f} Hz (found from {found}); {labelled}; blanked "
            f"+-{half:.3f} Hz around each line{wider}")


def _why_no_mode(peaks: list[Peak], labels: dict[int, tuple[str, int | None]],
                 bridge_snr_db: float, comb: bool) -> str | Message:
    """One line saying why no bridge mode was reported (for the notes)."""
    free = [p for i, p in enumerate(peaks) if i not in labels and np.isfinite(p.snr_db)]
    if not peaks:
        why = "no bridge mode: no peak in the band at all"
    elif not free:
        why = "no bridge mode: no peak in the band besides the labelled ones"
    else:
        best = max(free, key=lambda p: p.snr_db)
        if best.snr_db < bridge_snr_db:
            why = (f"no bridge mode: the strongest unlabelled peak ({best.frequency_hz:.3f} Hz) "
                   f"rises {best.snr_db:.1f} dB above the noise floor, a bridge mode needs "
                   f"{bridge_snr_db:.1f} dB")
        else:
            why = ("no bridge mode: the peaks strong enough are skirt ripples of stronger ones "
                   "or lie too far below the strongest peak")
    if comb:
        return Message(why, "; a walker's phone feels mostly the forced response at the pacing "
                       "harmonics, where the bridge's own vibration can stay under the noise: a "
                       "record made standing or jumping on the span, or many crossings combined (",
                       _CROWD, "), can show it")
    return why


#: A blind record's lowest mode this close to a pacing line (blank half-widths) is fitted
#: again as a fixed sensor's would be (:data:`FOREIGN_LINE_EXCLUDE_BLANKS`), to say what it
#: reads if the comb was someone else's.
SOMEONE_ELSE_NEAR_BLANKS = FOREIGN_LINE_EXCLUDE_BLANKS + 2.0


def _if_someone_else_walked(spec, fit_spec, peaks: list[Peak],
                            labels: dict[int, tuple[str, int | None]], sel: dict[str, Any],
                            mode_of: dict[int, BridgeMode], pacing: Any,
                            half: float) -> str | None:
    """A note for a blind record with a gait comb whose lowest mode sits near a pacing line:
    read as a walker's own record, the line's skirt stays in the mode fit; read as a person
    standing while someone else walks by (a fixed sensor), it is left out. Where the two
    readings differ by more than the mode's uncertainty the note gives the other one (the
    newcomer review: a standing record with a passer-by read 3.650 +- 0.025 Hz blind, 3.561
    told ``standing``, coupled 3.568), so the user can say which it was."""
    low = min(mode_of.values(), key=lambda m_: m_.frequency_hz)
    k = max(1, round(low.frequency_hz / pacing.pacing_hz))
    if abs(low.frequency_hz - k * pacing.pacing_hz) > SOMEONE_ELSE_NEAR_BLANKS * half:
        return None
    other, _, _ = _bridge_peaks(spec, fit_spec, peaks, labels, **{
        **sel, "gain": None, "line_half_width_hz": FOREIGN_LINE_EXCLUDE_BLANKS * half})
    near = [m_ for m_ in other.values()
            if abs(m_.frequency_hz - low.frequency_hz) <= 0.05 * low.frequency_hz]
    if not near:
        return None
    alt = min(near, key=lambda m_: abs(m_.frequency_hz - low.frequency_hz))
    if abs(alt.frequency_hz - low.frequency_hz) <= max(low.uncertainty_hz, alt.uncertainty_hz):
        return None
    return Message(
        f"read as the walker's own record (blind, a gait comb at {pacing.pacing_hz:.3f} Hz), "
        f"the lowest mode is {low.frequency_hz:.4f} +- {low.uncertainty_hz:.4f} Hz next to the "
        f"{k * pacing.pacing_hz:.3f} Hz line; fitted as a fixed sensor's record (the phone "
        f"still while someone else walked: the line's skirt left out), it reads "
        f"{alt.frequency_hz:.4f} +- {alt.uncertainty_hz:.4f} Hz. The two differ by more than "
        "their uncertainty: say which it was (", Parameter("activity", "walking", "standing", "deck"),
        ")")


def _bridge_peaks(
    spec, fit_spec, peaks: list[Peak], labels: dict[int, tuple[str, int | None]], *,
    min_bridge_snr_db: float, max_dynamic_range_db: float, weak_level_db: float,
    weak_extra_snr_db: float, cluster_spread_bins: float, gain=None,
    line_half_width_hz: float = 0.0,
) -> tuple[dict[int, BridgeMode], int, int]:
    """Bridge modes among the unlabelled peaks: ``{peak index: mode}``, skirt ripples, absorbed peaks.

    Skirt ripples of stronger candidates and peaks too far below the strongest
    are dropped; a candidate wider than a Hann tone is a random-response cluster
    whose frequency comes from :func:`fit_mode` on ``fit_spec``. For a steady
    record that is the rectangular-window periodogram of the same samples:
    independent ordinates, as the Whittle likelihood assumes (measured on
    synthetic ambient response: 1.1-1.5x the variance floor against 1.9-2.2x on
    the Hann spectrum); for a transient (a jump) it is the Hann spectrum, whose
    low leakage matters more there (:func:`_stationary`). The weaker candidates
    within max(2 half-bandwidths, 3 bins) of the fitted centre are absorbed (strongest first).
    ``line_half_width_hz`` > 0 keeps the bins that close to a ``pacing`` peak out of the fit
    (a fixed sensor's foreign comb, :data:`FOREIGN_LINE_EXCLUDE_BLANKS`).
    """
    res = spec.resolution_hz
    # skirt ripples of stronger bridge candidates, and peaks far below the strongest
    free_idx = {i for i in range(len(peaks)) if i not in labels}
    ripples = skirt_peaks(peaks, res, free_idx) & free_idx
    ripples_count = len(ripples)
    strongest = max((peaks[i].amplitude for i in free_idx - ripples), default=0.0)
    too_weak = set()
    for i in free_idx - ripples:
        below_db = 20.0 * np.log10(strongest / peaks[i].amplitude)
        if below_db > max_dynamic_range_db or (
                below_db > weak_level_db and peaks[i].snr_db < min_bridge_snr_db + weak_extra_snr_db):
            too_weak.add(i)

    # candidates, strongest first
    candidates = [i for i, p in enumerate(peaks)
                  if i not in labels and p.snr_db >= min_bridge_snr_db
                  and i not in ripples and i not in too_weak]
    mode_of: dict[int, BridgeMode] = {}
    absorbed: set[int] = set()
    lines_hz = tuple(peaks[i].frequency_hz for i, (lab, _) in labels.items() if lab == "pacing")
    # strongest first: a fitted cluster absorbs the weaker candidates inside its bandwidth
    for i in sorted(candidates, key=lambda j: -peaks[j].amplitude):
        if i in absorbed:
            continue
        p = peaks[i]
        mode = BridgeMode(p.frequency_hz, p.uncertainty_hz, p.snr, "peak",
                          bin_frequency_hz=p.bin_frequency_hz)
        kbin = _bin_of(spec, p)
        if excess_spread_bins(spec, kbin) > cluster_spread_bins:
            # a random-response cluster: fit its envelope instead of trusting the top ripple
            fit = fit_mode(fit_spec, kbin, gain=_gain_at(gain, p.frequency_hz),
                           exclude_hz=lines_hz, exclude_half_width_hz=line_half_width_hz)
            if fit is not None:
                mode = replace(mode, frequency_hz=fit.frequency_hz,
                               uncertainty_hz=max(fit.uncertainty_hz, p.uncertainty_hz),
                               source="response-fit")
                reach = max(2.0 * fit.half_bandwidth_hz, 3.0 * res)
                for j in candidates:
                    if j != i and j not in mode_of and abs(peaks[j].frequency_hz - fit.frequency_hz) <= reach:
                        absorbed.add(j)
        mode_of[i] = mode
    return mode_of, ripples_count, len(absorbed)


def _resonant_line_modes(rec: Recording, lines: list[tuple[float, float]], pacing_hz: float,
                         peaks: list[Peak], modes: list[BridgeMode], half: float, notes: list[str],
                         body: tuple[float, float, float] | None = None) -> list[BridgeMode]:
    """Bridge modes inside the blank of a walker's narrow pacing lines (step 5c).

    Each line from the ``RESONANCE_MIN_HARMONIC``-th harmonic up with no reported mode
    within its blank is fitted by a steady tone plus
    one mode driven and sensed through sin(pi t / T) over the crossing
    (:func:`pedsense.signal.resonance.fit_resonant_line`). A gain of at least
    ``RESONANCE_GAIN_DB`` with the mode within ``RESONANCE_MAX_OFFSET_BINS`` of the
    line is a resonant walker: the mode is reported at the fitted frequency, with
    ``RESONANCE_UNCERTAINTY_SCALE`` x hypot(1/T, xi f) as its sigma and the line's SNR,
    unless another mode of at least ``RESONANCE_ISOLATION_SNR_DB`` lies within
    ``RESONANCE_ISOLATION_REL`` of it.
    """
    res = 1.0 / rec.duration_s
    # the phone rides on the body, which the bridge drives through its transmissibility
    transfer = None if body is None else (lambda f_hz: transmissibility(f_hz, *body))
    found: list[BridgeMode] = []
    tried = 0
    for f_line, _ in lines:
        if round(f_line / pacing_hz) < RESONANCE_MIN_HARMONIC:
            continue
        if any(abs(m_.frequency_hz - f_line) <= half for m_ in modes):
            continue
        try:
            fit = fit_resonant_line(rec.acceleration_mps2, rec.sample_rate_hz, f_line,
                                    transfer=transfer)
        except InputError:
            continue  # too close to 0 Hz or Nyquist for the fit's band
        tried += 1
        if fit.gain_db < RESONANCE_GAIN_DB or abs(fit.offset_bins) > RESONANCE_MAX_OFFSET_BINS:
            continue
        beside = [m_.frequency_hz for m_ in modes
                  if abs(m_.frequency_hz / fit.frequency_hz - 1.0) < RESONANCE_ISOLATION_REL
                  and 20.0 * np.log10(max(m_.snr, 1e-300)) >= RESONANCE_ISOLATION_SNR_DB]
        if beside:
            notes.append(f"the pacing line at {f_line:.3f} Hz looks like a mode building up "
                         f"({fit.frequency_hz:.3f} Hz), but a clear mode at {beside[0]:.3f} Hz "
                         f"lies within {100 * RESONANCE_ISOLATION_REL:g} %: not reported")
            continue
        snr = min(peaks, key=lambda p: abs(p.frequency_hz - f_line)).snr if peaks else 0.0
        found.append(BridgeMode(frequency_hz=fit.frequency_hz,
                                uncertainty_hz=RESONANCE_UNCERTAINTY_SCALE * float(np.hypot(
                                    res, fit.damping_ratio * fit.frequency_hz)), snr=snr,
                                source="resonant-line", bin_frequency_hz=f_line))
        notes.append(f"the pacing line at {f_line:.3f} Hz holds a bridge mode building up over "
                     f"the crossing (resonant walker): {fit.frequency_hz:.3f} Hz, fit "
                     f"{fit.gain_db:.0f} dB better than a steady tone (residual {fit.excess_db:.1f} dB over noise)")
    # the evidence is the fit's gain, not the line's SNR: the chance that a line with no mode
    # in its blank passes the rule, over the lines tried in this record
    p_value = float(-np.expm1(tried * np.log1p(-RESONANCE_FALSE_RATE)))
    return [replace(m_, noise_p_value=p_value) for m_ in found]


def identify(
    recording: Recording,
    *,
    activity: str | None = None,
    speed_mps: float | None = None,
    span_m: float | None = None,
    pedestrian_mass_kg: float | None = None,
    position_m: float | None = None,
    bridge_mass_per_length_kgm: float | None = None,
    baseline: Recording | None = None,
    band_hz: tuple[float, float | None] = (1.0, None),
    min_bridge_snr_db: float = 12.0,
    min_peak_snr_db: float = 6.0,
    max_dynamic_range_db: float = 50.0,
    weak_level_db: float = 30.0,
    weak_extra_snr_db: float = 0.0,
    blank_hz: float = 0.12,
    cluster_spread_bins: float = 0.5,
    remove_pacing_lines: bool = True,
    find_humps: bool = True,
    resonant_lines: bool = True,
    body_filter: bool = True,
    gait_p_values: bool = True,
    use_metadata: bool = True,
) -> Identification:
    """Identify the footbridge frequencies in one pedestrian recording.

    Parameters
    ----------
    recording
        Vertical acceleration (m/s^2). Gaps: the longest continuous segment is used.
    activity
        ``"standing"``, ``"jumping"`` or ``"walking"``; ``"deck"`` for a sensor lying
        on the deck or fixed to the bridge (no body: no body resonance, no added mass,
        so ``empty_bridge_frequencies_hz`` are the identified ones); ``None`` = unknown
        (blind). Standing/jumping/deck skip the pacing search unless a comb is evident
        anyway (repeated jumps, someone walking past); walking enables camel-hump pairing.
    speed_mps, span_m
        Walking speed and span: the hump split unit v/L. Without them a walker is
        assumed to cross during the whole record (split unit 1/T).
    pedestrian_mass_kg, position_m, bridge_mass_per_length_kgm
        With a fixed pedestrian (standing/jumping) and ``span_m``, the
        empty-bridge frequencies are estimated (mode n = rank in the list); for
        a walker (mass, span and bridge mass, pacing found) with the crossing
        mean of the added mass (:data:`added_mass.CROSSING_PHI_SQUARED`). A fixed
        pedestrian's mass or position may be left out (span and bridge mass given): a
        prior stands in for it (:func:`added_mass.prior_empty_bridge_frequency_hz`:
        45-100 kg, 15-50 % of the span) and its spread enters each mode's
        ``empty_bridge_uncertainty_hz``.
    baseline
        Rigid-ground record of the same pedestrian: its spectral lines are masked.
    band_hz
        ``(low, high)``; ``high=None`` means 90 % of Nyquist. Above Nyquist is an error.
    min_bridge_snr_db
        SNR a single unlabelled peak needs to be called ``bridge``; raised for
        records with more than 2000 bins in the band so that noise passes it no
        more often than in a 45 s, 100 Hz record (:func:`false_alarm_snr_db`:
        13.3 dB for 5 min at 200 Hz, 13.8 dB for 10 min at 400 Hz).
    min_peak_snr_db
        SNR for a local maximum to be listed as a peak at all.
    max_dynamic_range_db
        A bridge peak must be within this many dB of the strongest bridge
        candidate (a 60 dB-down bump at the band edge is not a mode).
    weak_level_db, weak_extra_snr_db
        A bridge peak more than ``weak_level_db`` below the strongest candidate
        needs ``weak_extra_snr_db`` more SNR (default 0: off; +4 dB changed no
        f_b1 outcome in 240 validation cases and lost some f_b2).
    blank_hz
        Half-width of the pacing-harmonic blanking (widened to 2.5 bins).
    cluster_spread_bins
        A bridge peak whose power spreads more than this (bins, beyond a Hann
        tone) is a random-response cluster; its frequency is then that of a
        single-mode response fitted to the cluster (:func:`fit_mode`)
        rather than the log-parabola through its highest ripple.
    remove_pacing_lines
        Where a pacing comb is found, regress its observed lines out of the
        record (slowly modulated sinusoids, :func:`pedsense.signal.harmonics.remove_lines`)
        and search the residual for bridge peaks, so a mode beside a strong
        harmonic is not lost in its window leakage. Pacing peaks are reported
        from the original spectrum.
    find_humps
        Pair camel humps on moving-sensor records (step 6); off, every such peak
        is judged on its own.
    resonant_lines
        On a walker's record of one crossing, look for a bridge mode inside the blank of
        each narrow pacing line from its build-up over the crossing (step 5c,
        :mod:`pedsense.signal.resonance`; ~10 ms a line); off, such modes are lost.
    body_filter
        The phone records the pedestrian's body, which the bridge drives through
        the body's transmissibility; where a pacing comb was found, the response
        fit (:func:`fit_mode`) includes |H(f)|^2 of the paper's walking body
        model (Eq. 3) at that pacing rate, with the given mass or
        :data:`added_mass.TYPICAL_BODY_MASS_KG` (docs/identification.md, step 9).
        Set False for a phone carried some other way (a sensor on the bridge is
        ``activity="deck"``, which never applies the filter).
    gait_p_values
        In a record of the walker's own gait, each mode's ``noise_p_value`` is at least the
        share of real walks that held a gait or phone artefact as strong
        (:func:`gait_noise.gait_p_value`; step 9); False leaves the white-noise p-value alone
        (what ``scripts/calibrate_gait_peaks.py`` calibrates against).
    use_metadata
        Take missing hints from ``recording.metadata`` (set False for a truly
        blind run of a simulated record that carries its own truth).
    """
    if not isinstance(recording, Recording):
        raise InputError(f"identify() needs a Recording, got {type(recording).__name__}")
    hints, notes = _read_hints(
        recording, use_metadata, activity=activity, speed_mps=speed_mps, span_m=span_m,
        pedestrian_mass_kg=pedestrian_mass_kg, position_m=position_m,
        bridge_mass_per_length_kgm=bridge_mass_per_length_kgm)
    activity, speed, span = hints.activity, hints.speed, hints.span
    mass, position, mb = hints.mass, hints.position, hints.mb

    rec, step_notes = _analysed_record(recording, activity)  # step 1
    notes += step_notes
    spec = spectrum(rec)
    band = resolve_band(spec, band_hz)
    # steps 2-3: noise floor (2 Hz window), peaks with their sub-bin frequency (step 5b
    # replaces all three)
    widened = False
    floor = _step_floor(spec, band, widened)
    peaks = find_peaks(spec, band_hz=band, floor=floor, min_snr_db=min_peak_snr_db)
    res = spec.resolution_hz

    # step 4: the comb; a record that moves at a walker's own gait level gets a walk's test
    beside_line = motion_beside_line_rms(rec, spec)
    gait_level = (activity is None or activity == "walking") and \
        beside_line >= GAIT_MOTION_BESIDE_LINE_RMS_MPS2
    pacing, step_notes = _pacing_comb(spec, peaks, floor, band, res, activity, gait_level,
                                      beside_line)
    notes += step_notes
    base_lines, pacing, step_notes = _baseline_mask(baseline, band, pacing, activity)  # step 5
    notes += step_notes
    if _fixed_sensor(activity, pacing, speed):
        # steps 2-3 again on the floor widened with the frequency (:func:`_step_floor`); the
        # comb was looked for on the 2 Hz one in every record
        widened = True
        floor = _step_floor(spec, band, widened)
        peaks = find_peaks(spec, band_hz=band, floor=floor, min_snr_db=min_peak_snr_db)
    half = blank_half_width_hz(res, blank_hz)
    stride_seen_hz = () if pacing is None else pacing.stride_lines_hz  # before own gait adds f_p/2
    pacing, own_gait, gait_mps2, rms_mps2 = _own_gait(rec, peaks, pacing, half, activity,
                                                      gait_level)
    labels = _pacing_labels(peaks, pacing, base_lines, half)
    if pacing is not None:
        notes.append(_pacing_note(pacing, stride_seen_hz, labels, half))

    # step 5b: the bridge search runs on the record with its narrow pacing lines regressed out
    lines: list[tuple[float, float]] = []
    analysed = rec  # the record behind ``spec`` (the residual once pacing lines are removed)
    if remove_pacing_lines and pacing is not None:
        lines, analysed, spec, floor, peaks, labels, step_notes = _regress_pacing_lines(
            rec, spec, floor, peaks, labels, pacing, base_lines, band, res, half, min_peak_snr_db,
            widened)
        notes += step_notes

    labels = _pedestrian_labels(spec, peaks, labels, activity, mass, pacing, res)  # step 7
    bridge_snr_db, step_notes = _bridge_threshold(spec, band, min_bridge_snr_db)  # steps 6, 9
    notes += step_notes
    pairs, labels, step_notes = _hump_pairs(  # step 6
        rec, spec, peaks, labels, activity, speed, span, pacing, find_humps, bridge_snr_db,
        min_peak_snr_db)
    notes += step_notes

    # step 9: bridge modes among the peaks left, each reported once
    fit_spec = spectrum(analysed, window="boxcar") if _stationary(analysed) else spec
    sel = dict(min_bridge_snr_db=bridge_snr_db, max_dynamic_range_db=max_dynamic_range_db,
               weak_level_db=weak_level_db, weak_extra_snr_db=weak_extra_snr_db,
               cluster_spread_bins=cluster_spread_bins,
               gain=_body_gain(activity, mass, pacing) if body_filter else None,
               line_half_width_hz=(FOREIGN_LINE_EXCLUDE_BLANKS * half
                                   if pacing is not None and activity in FIXED_SENSOR else 0.0))
    mode_of, pairs, labels, ripples_count, step_notes = _bridge_modes(
        spec, fit_spec, peaks, labels, pairs, band, sel, activity, pacing, half)
    notes += step_notes
    mode_of, kept_pairs, duplicate_peaks, step_notes = _one_report_each(
        spec, fit_spec, peaks, mode_of, pairs, band, sel["gain"], res)
    notes += step_notes
    labelled, modes = _labelled_peaks(peaks, labels, mode_of, duplicate_peaks)
    modes.extend(m_ for _, m_ in kept_pairs)
    found, step_notes = _resonant_modes(  # step 5c
        rec, lines, pacing, peaks, modes, half, activity, speed, span, mass, resonant_lines,
        body_filter)
    modes.extend(found)
    notes += step_notes
    # step 9's p-values, in frequency order (the widened floor's table where that floor is
    # widened over most of the band, :func:`_widened_table`; in a walker's own gait, at least
    # the gait's own, :mod:`gait_noise`)
    modes = _with_noise_p_values(modes, spec, band, widened and _widened_table(spec, band),
                                 gait=(own_gait or gait_level) and gait_p_values)
    if ripples_count:  # step 8
        notes.append(f"{ripples_count} peak(s) left 'unknown' as skirt ripples of a stronger peak")
    if pacing is not None and activity not in FIXED_SENSOR:  # step 6's: a moving sensor
        note = _close_modes_note(modes)
        if note:
            notes.append(note)

    modes, empty, step_notes = _empty_bridge(  # step 10
        modes, activity, pacing, mass, position, span, mb)
    notes += step_notes
    if not modes:
        walker_comb = pacing is not None and activity not in FIXED_SENSOR
        notes.append(_why_no_mode(peaks, labels, bridge_snr_db, walker_comb))
    if own_gait:
        notes.append(_own_gait_note(gait_mps2, rms_mps2, beside_line, bool(modes)))
    elif gait_level and pacing is None:
        notes.append(f"the record moves at {beside_line:.2f} m/s2 RMS outside its strongest line, "
                     "a walker's own gait, yet no gait comb was found: its strongest lines may be "
                     "the gait's" + ("; each mode's p-value is at least the share of real walks "
                                     "that held an artefact as strong" if modes else ""))

    return Identification(
        bridge_frequencies_hz=tuple(m_.frequency_hz for m_ in modes),
        pacing_hz=None if pacing is None else pacing.pacing_hz,
        resolution_hz=res,
        peaks=tuple(labelled),
        empty_bridge_frequencies_hz=empty,
        modes=tuple(modes),
        band_hz=band,
        notes=tuple(notes),
        spectrum=spec,
        noise_floor=np.asarray(floor),
        bridge_threshold_db=float(bridge_snr_db),
        analysed_s=(float(rec.time_s[0]), float(rec.time_s[-1])),
        regressed_pacing_hz=tuple(float(f) for f, _ in lines),
        activity=activity,
    )


@dataclass(frozen=True)
class _Hints:
    """What :func:`identify` knows of the record, given or from its metadata; ``None`` where
    unknown. ``activity`` is lower case, one of :data:`ACTIVITIES` (``None`` = blind); ``speed``
    m/s, ``span`` m, ``mass`` the pedestrian's kg and ``mb`` the bridge's mass per length, kg/m,
    each within its range (:mod:`pedsense.model.limits`); ``position`` m from a support (checked
    against the span in step 10)."""

    activity: str | None
    speed: float | None
    span: float | None
    mass: float | None
    position: float | None
    mb: float | None


def _read_hints(recording: Recording, use_metadata: bool, *, activity: str | None,
                speed_mps: float | None, span_m: float | None, pedestrian_mass_kg: float | None,
                position_m: float | None, bridge_mass_per_length_kgm: float | None,
                ) -> tuple[_Hints, list[str]]:
    """:func:`identify`'s hints before step 1: each one given, else (``use_metadata``) the
    recording's metadata value, checked; with a note naming those taken from the metadata
    (``[]`` without any). A hint out of its range is an :class:`InputError`."""
    meta = dict(recording.metadata) if use_metadata else {}
    taken: list[Parameter] = []  # the hints that came from the metadata, said in a note
    activity = _hint(activity, meta, "activity", taken)
    if activity is not None:
        activity = str(activity).strip().lower()
        if activity not in ACTIVITIES:
            raise InputError(f"activity must be one of {', '.join(ACTIVITIES)}, got {activity!r}")
    speed = _in_range("speed_mps", _hint(speed_mps, meta, "speed_mps", taken), SPEED_RANGE_MPS, "m/s")
    span = _in_range("span_m", _hint(span_m, meta, "span_m", taken), SPAN_RANGE_M, "m")
    mass = _in_range("pedestrian_mass_kg", _hint(pedestrian_mass_kg, meta, "pedestrian_mass_kg", taken),
                     PEDESTRIAN_MASS_RANGE_KG, "kg")
    pos_raw = _hint(position_m, meta, "position_m", taken)
    position = None if pos_raw is None else float(pos_raw)
    mb = _in_range("bridge_mass_per_length_kgm",
                   _hint(bridge_mass_per_length_kgm, meta, "bridge_mass_per_length_kgm", taken),
                   MASS_PER_LENGTH_RANGE_KGM, "kg/m")
    notes: list[str] = []
    if taken:
        listed: list[object] = [taken[0]]
        for p in taken[1:]:
            listed += [", ", p]
        notes.append(Message("hints from the recording's metadata: ", *listed, " (a simulated "
                             "record's sidecar holds its truth; ",
                             Parameter("use_metadata", False), " runs blind)"))
    return _Hints(activity, speed, span, mass, position, mb), notes


def _analysed_record(recording: Recording, activity: str | None) -> tuple[Recording, list[str]]:
    """Step 1's record: the longest continuous segment of ``recording``, without an exactly
    still start or end (:func:`_without_silent_ends`) and, for a standing, jumping or deck
    record, its longest still part (:func:`_still_part`); with the notes saying what was left
    out."""
    notes: list[str] = []
    segs = recording.segments()
    rec = max(segs, key=lambda r: r.n_samples)
    if len(segs) > 1:
        notes.append(f"record has {len(segs) - 1} gap(s); analysed the longest segment "
                     f"({rec.duration_s:.1f} s)")
    rec, lead_s, trail_s = _without_silent_ends(rec)
    if lead_s or trail_s:
        still = " and ".join(w for w in (lead_s and f"its first {lead_s:.2f} s",
                                          trail_s and f"its last {trail_s:.2f} s") if w)
        notes.append(f"analysed {rec.time_s[0]:.2f}-{rec.time_s[-1]:.2f} s: the record is "
                     f"exactly still for {still} (a pedestrian not yet or no longer on the span)")
    rec = _still_part(rec, activity, notes)
    return rec, notes


def _pacing_comb(spec: Spectrum, peaks: list[Peak], floor: np.ndarray, band: tuple[float, float],
                 res: float, activity: str | None, gait_level: bool, beside_line_rms: float,
                 ) -> tuple[PacingEstimate | None, list[str]]:
    """Step 4's comb: the pacing estimate (``None`` without a comb), its cadence wander and
    stride lines, with the notes on what was found.

    The strict test (f_p, 2 f_p and 3 f_p all seen, :func:`pacing.find_pacing`) first. A walk
    needs f_p and 2 f_p only, and so does a record of no declared activity at a walker's own
    gait level (``gait_level``: ``beside_line_rms``, its motion outside its strongest line, at
    least :data:`GAIT_MOTION_BESIDE_LINE_RMS_MPS2`); at that level f_p and three higher lines
    pass without 2 f_p. A stride comb (odd multiples of f_p / 2) is tried except for a
    jumper. A standing person's or a deck sensor's comb is someone else's (a walker on the
    span) or, with stride lines, says the phone itself walked.
    """
    notes: list[str] = []
    pacing: PacingEstimate | None = find_pacing(spec, peaks, floor, band_hz=band)
    foreign_comb = False  # an ordinary gait comb in a standing person's or a deck record
    if activity in ("standing", "deck"):
        # a person standing still (or a sensor on the deck) has no gait, but someone else
        # walking on the span puts their comb into the record through the bridge: the strict
        # test (f_p, 2 f_p and 3 f_p all seen) keeps those lines out of the bridge list
        who = "a standing person's" if activity == "standing" else "a deck sensor's"
        foreign_comb = pacing is not None
        if pacing is None:
            # a stride comb (odd multiples of f_p / 2) is a leg's swing, which does not reach
            # the bridge: this phone itself was carried by a walker
            pacing = find_stride_pacing(spec, floor, band_hz=band)
            if pacing is not None:
                notes.append(Message(
                    f"a stride comb (leg swing at {pacing.pacing_hz / 2:.3f} Hz) in {who} "
                    "record: the phone itself was walking, not "
                    f"{'standing' if activity == 'standing' else 'on the deck'}; "
                    "its lines are labelled pacing (check ", _ACTIVITY, ")"))
    else:
        if pacing is None and (activity == "walking" or gait_level):
            # the user says it is a walk, or the record moves like one: f_p and 2 f_p suffice,
            # and at a gait's level f_p and three higher lines (a stretch of a real walk can
            # lose its second line: GAIT_LINES_WITHOUT_SECOND)
            pacing = find_pacing(spec, peaks, floor, band_hz=band, min_harmonic_snr_db=6.0,
                                 require_third=False,
                                 lines_without_second=GAIT_LINES_WITHOUT_SECOND if gait_level else 0)
            if pacing is not None and activity is None:
                notes.append(f"the comb was found with a walk's test: the record moves at "
                             f"{beside_line_rms:.2f} m/s2 RMS outside its strongest line, a "
                             "walker's own gait")
        if pacing is None and activity != "jumping":
            pacing = find_stride_pacing(spec, floor, band_hz=band)
            if pacing is not None:
                notes.append(f"pacing from a stride comb (leg swing at {pacing.pacing_hz / 2:.3f} Hz)")
        if pacing is not None and activity == "jumping":
            notes.append(f"repeated-jump comb at {pacing.pacing_hz:.3f} Hz")
    if pacing is not None:
        wander, centre, extent = cadence_wander_hz(spec, floor, pacing)
        if wander > 0:
            pacing = replace(pacing, wander_hz=wander, wander_centre_hz=centre,
                             wander_extent_hz=extent)
            notes.append(f"the cadence wanders (a real gait): line k spreads over k x "
                         f"{wander:.3f} Hz (sigma) and is blanked over "
                         f"{WANDER_SIGMAS:g} or more sigmas (pacing.wander_half_width_hz)")
        # after the wander: a wandering cadence spreads the stride lines too
        if activity != "jumping" and not pacing.stride_lines_hz:
            pacing = with_stride_lines(pacing, peaks, res, band_hz=band)
            if pacing.stride_lines_hz:
                notes.append(f"{len(pacing.stride_lines_hz)} stride line(s) (odd multiples of "
                             f"f_p/2: a phone on the leg) labelled pacing")
        if foreign_comb:
            if pacing.stride_lines_hz:  # a leg's swing does not reach the bridge
                notes.append(Message(f"a gait comb at {pacing.pacing_hz:.3f} Hz with stride lines "
                                     f"in a record declared {activity}: the phone itself was "
                                     "probably walking (check ", _ACTIVITY, "); its lines are "
                                     "labelled pacing"))
            else:
                notes.append(f"a gait comb at {pacing.pacing_hz:.3f} Hz in {who} record: "
                             "someone else walking on the span; its lines are labelled pacing")
    return pacing, notes


def _baseline_mask(baseline: Recording | None, band: tuple[float, float],
                   pacing: PacingEstimate | None, activity: str | None,
                   ) -> tuple[list[float], PacingEstimate | None, list[str]]:
    """Step 5: the rigid-ground ``baseline``'s spectral lines (Hz, ``[]`` without one), the
    pacing (the baseline's where the record showed none, except standing or deck) and the
    notes. A baseline that is no :class:`Recording` is an :class:`InputError`."""
    notes: list[str] = []
    base_lines: list[float] = []
    if baseline is not None:
        if not isinstance(baseline, Recording):
            raise InputError("baseline must be a Recording")
        bnyq = 0.5 * baseline.sample_rate_hz
        bband = (band[0], min(band[1], 0.9 * bnyq))
        base_lines, base_pacing = baseline_lines(baseline, band_hz=bband)
        notes.append(f"baseline: masked {len(base_lines)} pedestrian line(s)")
        if pacing is None and base_pacing is not None and activity not in ("standing", "deck"):
            pacing = base_pacing
            notes.append(f"pacing taken from the baseline: {base_pacing.pacing_hz:.3f} Hz")
    return base_lines, pacing, notes


def _own_gait(rec: Recording, peaks: list[Peak], pacing: PacingEstimate | None, half: float,
              activity: str | None, gait_level: bool,
              ) -> tuple[PacingEstimate | None, bool, float, float]:
    """Step 4's own-gait test: ``(pacing, own_gait, gait_mps2, rms_mps2)``, the strongest pacing
    line's amplitude and the record's RMS (0 where not measured: no comb, or a fixed sensor)
    and whether either reaches the walker's own gait motion (:data:`GAIT_MOTION_MPS2`,
    :data:`GAIT_RMS_MPS2`) or the record moves at a gait's level beside its strongest line
    (``gait_level``); then the pacing is open-ended, with the f_p/2 stride line."""
    # the walker's own gait motion (a pacing line of metres per second squared, which no
    # bridge's forced response reaches): a body's gait has lines at every multiple of f_p / 2
    # up to 25 Hz (pacing.OPEN_COMB_TOP_HZ), so all of them are blanked there (measured on 80
    # real walks over a simulated bridge: modes more than 3 % from every FE mode 90 -> 61 at
    # 1 N ambient and 95 -> 66 at 30 N, true ones 3 and 4 either way; the 690 validate cases
    # of seeds 2026 and 4242 are unchanged, no simulated walker reaching the level)
    gait_mps2 = rms_mps2 = 0.0
    own_gait = False
    if pacing is not None and activity not in FIXED_SENSOR:
        gait_mps2 = max((p.amplitude for p in peaks
                         if harmonic_of(p.frequency_hz, pacing, half) is not None), default=0.0)
        rms_mps2 = float(np.std(rec.acceleration_mps2))
        own_gait = gait_mps2 >= GAIT_MOTION_MPS2 or rms_mps2 >= GAIT_RMS_MPS2 or gait_level
        if own_gait:
            pacing = replace(pacing, open_ended=True,
                             stride_lines_hz=pacing.stride_lines_hz or (0.5 * pacing.pacing_hz,))
    return pacing, own_gait, gait_mps2, rms_mps2


def _pacing_labels(peaks: list[Peak], pacing: PacingEstimate | None, base_lines: list[float],
                   half: float) -> dict[int, tuple[str, int | None]]:
    """Steps 4 and 5's labels, ``{peak index: ("pacing", k)}``: the peaks within ``half`` of the
    comb's line k (:func:`pacing.harmonic_of`; k = 0 a stride line), else of a baseline line
    (k ``None``)."""
    labels: dict[int, tuple[str, int | None]] = {}
    for i, p in enumerate(peaks):
        if pacing is not None:
            k = harmonic_of(p.frequency_hz, pacing, half)
            if k is not None:
                labels[i] = ("pacing", k)
                continue
        if any(abs(p.frequency_hz - b) <= half for b in base_lines):
            labels[i] = ("pacing", None)
    return labels


def _fixed_sensor(activity: str | None, pacing: PacingEstimate | None,
                  speed: float | None) -> bool:
    """Whether steps 2-3 judge the record as a fixed sensor's, on the widened floor
    (:func:`_step_floor`): declared standing, jumping or deck, or blind with neither a gait
    comb (step 4, or a baseline's), nor a speed (step 6 treats either as a moving sensor)."""
    return activity in FIXED_SENSOR or (activity is None and pacing is None and speed is None)


#: A fixed sensor's noise p-values take the widened floor's white-noise table
#: (:data:`peaks.NOISE_PEAK_RATE_TABLE_WIDENED`) where the floor widens over at least this
#: share of the band's bins, relative to the share in the table's own calibration (100 Hz, band
#: 1-45 Hz: 47-88 % of the bins, by the record's length); else the 2 Hz floor's table. With a
#: narrow band or a low sample rate the floor hardly widens (blind white noise, 22 s: 20 Hz
#: sampling, 32 % widened, 4.0 % of records with a false mode where the 2 Hz table predicts
#: 2.9 % and the widened one 1.5 %; a 1-10 Hz band at 100 Hz, 39 %: 3.3, 3.2 and 1.7 %).
WIDENED_TABLE_MIN_SHARE = 0.8


def _widened_table(spec: Spectrum, band: tuple[float, float]) -> bool:
    """Whether a fixed sensor's record's p-values take the widened floor's table
    (:data:`WIDENED_TABLE_MIN_SHARE`)."""
    df = spec.bin_spacing_hz
    f = np.arange(0.0, 50.0 + 0.5 * df, df)  # the calibration's grid: 100 Hz, the same bins
    calibration = Spectrum(f, np.ones_like(f), df, spec.resolution_hz, "amplitude", "hann",
                           100.0, int(round(100.0 / spec.resolution_hz)))
    reference = widened_share(calibration, (1.0, 45.0))  # the calibration's band
    return reference > 0 and widened_share(spec, band) >= WIDENED_TABLE_MIN_SHARE * reference


def _step_floor(spec: Spectrum, band: tuple[float, float], widened: bool,
                ignore: np.ndarray | None = None) -> np.ndarray:
    """Step 2's noise floor: the 2 Hz running median (:func:`peaks.noise_floor`), widened
    with the frequency to :data:`peaks.FLOOR_RELATIVE_WINDOW` f inside ``band`` for a fixed
    sensor's record (``widened``, :func:`_fixed_sensor`). A damped bridge mode at 5-8 Hz fills
    a 2 Hz window and lifts its median, so its peak cannot stand 12 dB over it; a walker's
    record keeps the 2 Hz window, which its narrow pacing lines and their remnants were tuned
    with (widened there too, the walking example listed 10 modes instead of 3)."""
    return noise_floor(spec, ignore=ignore, band_hz=band,
                       relative_window=FLOOR_RELATIVE_WINDOW if widened else 0.0)


def _regress_pacing_lines(
    rec: Recording, spec: Spectrum, floor: np.ndarray, peaks: list[Peak],
    labels: dict[int, tuple[str, int | None]], pacing: PacingEstimate, base_lines: list[float],
    band: tuple[float, float], res: float, half: float, min_peak_snr_db: float,
    widened: bool = False,
) -> tuple[list[tuple[float, float]], Recording, Spectrum, np.ndarray, list[Peak],
           dict[int, tuple[str, int | None]], list[str]]:
    """Step 5b: regress the narrow observed pacing lines (:func:`_pacing_lines`) out of ``rec``
    (:func:`harmonics.remove_lines`) and search the residual for peaks again.

    Returns ``(lines, analysed, spec, floor, peaks, labels, notes)``: the regressed lines
    ``(frequency, amplitude)``; the residual record, its spectrum and noise floor (without the
    bins the regression emptied); the peaks, the labelled ones kept from the original spectrum
    and the residual's new ones (not on the comb, a baseline line or a line's remnant), in
    frequency order, with their labels re-indexed. Where no line is regressed (none narrow
    enough, or the record too long: :data:`MAX_LINE_REMOVAL_CELLS`) the inputs come back.
    ``widened``: a fixed sensor's record, whose floor widens with the frequency
    (:func:`_step_floor`).
    """
    notes: list[str] = []
    analysed = rec
    lines = _pacing_lines(spec, peaks, labels, pacing, rec.duration_s)
    cells = rec.n_samples * len(lines) * 2 * (DEFAULT_ENVELOPE_TERMS + 1)
    if lines and cells > MAX_LINE_REMOVAL_CELLS:
        notes.append(f"record too long to regress its {len(lines)} pacing line(s) out "
                     f"({rec.n_samples} samples); they are blanked only")
        lines = []
    if lines:
        resid = remove_lines(rec.acceleration_mps2, rec.sample_rate_hz, [f for f, _ in lines])
        analysed = replace(rec, acceleration_mps2=resid)
        spec = spectrum(analysed)
        # the regression empties +-2 bins around each line (measured on white noise:
        # -20 dB at 1 bin, -3 ... -7 dB at 2, nothing at 3): those bins are no noise
        # level, and in a short record they pulled the running median down by up to 8 dB,
        # so noise peaks beside the lines passed the bridge threshold
        emptied = np.zeros(spec.frequency_hz.size, bool)
        for f_line, _ in lines:
            emptied |= np.abs(spec.frequency_hz - f_line) <= LINE_EMPTIED_BINS * spec.resolution_hz
        floor = _step_floor(spec, band, widened, ignore=emptied)
        kept = [(p, labels[i]) for i, p in enumerate(peaks) if i in labels]
        # what the envelope basis cannot hold of a line (entry/exit transients) leaks to
        # just beyond its +-2 bins: measured 2.6-3 bins out and 39-48 dB under the line,
        # where real modes beside a line were 20-25 dB under it. The blank stays: a
        # resonant walker's line (paper Fig. 18, case 4) leaves remnants only 29 dB under
        # it inside the blank, which a core-only blank reported as modes
        remnant = max(half, REMNANT_BINS * res)

        def is_remnant(p: Peak) -> bool:
            return any(abs(p.frequency_hz - f) <= remnant
                       and 20.0 * np.log10(a / max(p.amplitude, 1e-300)) > REMNANT_BELOW_DB
                       for f, a in lines)

        fresh = [p for p in find_peaks(spec, band_hz=band, floor=floor, min_snr_db=min_peak_snr_db)
                 if harmonic_of(p.frequency_hz, pacing, half) is None and not is_remnant(p)
                 and not any(abs(p.frequency_hz - b) <= half for b in base_lines)]
        merged = sorted([(p, lab) for p, lab in kept] + [(p, None) for p in fresh],
                        key=lambda t: t[0].frequency_hz)
        peaks = [p for p, _ in merged]
        labels = {i: lab for i, (_, lab) in enumerate(merged) if lab is not None}
        notes.append(f"{len(lines)} pacing line(s) regressed out before the bridge search "
                     "(pacing peaks keep their original spectrum values)")
    return lines, analysed, spec, floor, peaks, labels, notes


def _pedestrian_labels(spec: Spectrum, peaks: list[Peak], labels: dict[int, tuple[str, int | None]],
                       activity: str | None, mass: float | None, pacing: PacingEstimate | None,
                       res: float) -> dict[int, tuple[str, int | None]]:
    """Step 7: ``labels`` with ``("pedestrian", None)`` added for each unlabelled peak within 5 %
    of the body's own frequency (a standing body's, or a walker's with mass and pacing) and
    broader than max(6 bins, 10 % of it) at half power."""
    labels = dict(labels)
    ped_hz: float | None = None
    if activity in ("standing", "jumping"):
        m, c, k = standing_pedestrian(mass or TYPICAL_BODY_MASS_KG)  # f_ped does not depend on it
        ped_hz = natural_frequency_hz(m, k)
    elif activity == "walking" and mass is not None and pacing is not None:
        try:
            m, c, k = walking_pedestrian(mass, pacing.pacing_hz)
            ped_hz = natural_frequency_hz(m, k)
        except InputError:
            ped_hz = None
    if ped_hz is not None:
        for i, p in enumerate(peaks):
            if i in labels:
                continue
            if (abs(p.frequency_hz - ped_hz) <= 0.05 * ped_hz
                    and _half_power_width_hz(spec, p) > max(6 * res, 0.1 * ped_hz)):
                labels[i] = ("pedestrian", None)
    return labels


def _bridge_threshold(spec: Spectrum, band: tuple[float, float],
                      min_bridge_snr_db: float) -> tuple[float, list[str]]:
    """The SNR (dB) a bridge peak needs (steps 6 and 9): ``min_bridge_snr_db``, raised for a
    long record (:func:`false_alarm_snr_db`), with a note where it was."""
    notes: list[str] = []
    bridge_snr_db = false_alarm_snr_db(spec, band, min_bridge_snr_db)
    if bridge_snr_db > min_bridge_snr_db + 0.05:
        notes.append(f"long record: bridge peaks need {bridge_snr_db:.1f} dB so that no more noise "
                     "passes than in a 45 s, 100 Hz record")
    return bridge_snr_db, notes


def _hump_pairs(rec: Recording, spec: Spectrum, peaks: list[Peak],
                labels: dict[int, tuple[str, int | None]], activity: str | None,
                speed: float | None, span: float | None, pacing: PacingEstimate | None,
                find_humps: bool, bridge_snr_db: float, min_peak_snr_db: float,
                ) -> tuple[list[Any], dict[int, tuple[str, int | None]], list[str]]:
    """Step 6: a moving sensor's camel-hump pairs among the unlabelled peaks
    (:func:`humps.find_hump_pairs`), the stronger hump at most 2 dB under the bridge threshold
    and the weaker :data:`HUMP_WEAKER_EXTRA_DB` above the peak threshold; ``(pairs, labels, notes)``
    with both humps of each pair labelled ``("hump", order)``. A walk (or a blind record with a
    comb or a speed) is a moving sensor; one longer than :data:`MAX_BLIND_CROSSING_S` without
    speed and span is not paired."""
    notes: list[str] = []
    labels = dict(labels)
    moving = find_humps and (
        activity == "walking" or (activity is None and (pacing is not None or speed is not None)))
    pairs = []
    if moving and (speed is None or span is None) and rec.duration_s > MAX_BLIND_CROSSING_S:
        missing = " and ".join(n for n, v in (("speed", speed), ("span", span)) if v is None)
        notes.append(f"no camel-hump pairing: a {rec.duration_s:.0f} s record is not one crossing "
                     f"and the {missing} {'was' if ' and ' not in missing else 'were'} not given")
        moving = False
    if moving:
        free = [p for i, p in enumerate(peaks) if i not in labels]
        crossing = rec.duration_s
        pairs = find_hump_pairs(spec, free, speed_mps=speed, span_m=span, crossing_s=crossing)
        pairs = [h for h in pairs if max(h.left.snr_db, h.right.snr_db) >= bridge_snr_db - 2.0
                 and min(h.left.snr_db, h.right.snr_db) >= min_peak_snr_db + HUMP_WEAKER_EXTRA_DB]
        index_of = {id(p): i for i, p in enumerate(peaks)}
        for h in pairs:
            labels[index_of[id(h.left)]] = ("hump", h.order)
            labels[index_of[id(h.right)]] = ("hump", h.order)
        if speed is None or span is None:
            notes.append("hump split unit taken as 1/T (one crossing over the whole record)")
    return pairs, labels, notes


def _bridge_modes(
    spec: Spectrum, fit_spec: Spectrum, peaks: list[Peak],
    labels: dict[int, tuple[str, int | None]], pairs: list[Any], band: tuple[float, float],
    sel: dict[str, Any], activity: str | None, pacing: PacingEstimate | None, half: float,
) -> tuple[dict[int, BridgeMode], list[Any], dict[int, tuple[str, int | None]], int, list[str]]:
    """Step 9 (with step 8's skirt ripples): the single-peak modes among the unlabelled peaks
    (:func:`_bridge_peaks` with the rules ``sel``), after the hump pairs that no lower mode
    confirms are unpaired (:func:`_pair_order_consistent`) and, in a record without a gait
    comb, the ripples of the pedestrian's own damped response dropped
    (:func:`_body_mode_ripples`).

    Returns ``(mode_of, pairs, labels, ripples_count, notes)``: ``{peak index: mode}``, the
    confirmed pairs, the labels without the unpaired humps, the number of skirt ripples (its
    note comes later) and the notes, with a blind record's other reading where its lowest mode
    sits by a pacing line (:func:`_if_someone_else_walked`).
    """
    notes: list[str] = []
    labels = dict(labels)
    bridge_snr_db = sel["min_bridge_snr_db"]
    mode_of, ripples_count, absorbed_count = _bridge_peaks(spec, fit_spec, peaks, labels, **sel)
    # a hump pair is mode n >= 2, so a lower mode must exist, near f / n^2 on a simply
    # supported span: a pair below every single-peak mode whose mode 1 would fall below the
    # band is unconfirmed (measured: a noise peak 3/T below mode 1 paired with it as "order 3")
    lowest = min((m.frequency_hz for m in mode_of.values()), default=float("inf"))
    single = [m.frequency_hz for m in mode_of.values()]
    unconfirmed = [h for h in pairs if (h.midpoint_hz < lowest
                                        and h.midpoint_hz / (h.order or 2) ** 2 < band[0])
                   or not _pair_order_consistent(h, single)]
    if unconfirmed:
        index_of = {id(p): i for i, p in enumerate(peaks)}
        for h in unconfirmed:
            labels.pop(index_of[id(h.left)], None)
            labels.pop(index_of[id(h.right)], None)
        pairs = [h for h in pairs if h not in unconfirmed]
        notes.append(f"{len(unconfirmed)} hump pair(s) unpaired: their order puts mode 1 below "
                     "the band, or no lower single-peak mode sits where it says (f_n ~ n^2 f_1)")
        mode_of, ripples_count, absorbed_count = _bridge_peaks(spec, fit_spec, peaks, labels, **sel)
    if absorbed_count:
        notes.append(f"{absorbed_count} peak(s) left 'unknown' inside the bandwidth of a fitted mode")
    if activity is None and pacing is not None and mode_of:
        note = _if_someone_else_walked(spec, fit_spec, peaks, labels, sel, mode_of, pacing, half)
        if note:
            notes.append(note)
    if pacing is None and activity not in ("walking", "deck"):
        body_ripples = _body_mode_ripples(peaks, mode_of, bridge_snr_db)
        for i in body_ripples:
            del mode_of[i]
        if body_ripples:
            notes.append(f"{len(body_ripples)} weak peak(s) below a much stronger mode left "
                         "'unknown' (ripples of the pedestrian's own damped response)")
    return mode_of, pairs, labels, ripples_count, notes


def _one_report_each(
    spec: Spectrum, fit_spec: Spectrum, peaks: list[Peak], mode_of: dict[int, BridgeMode],
    pairs: list[Any], band: tuple[float, float], gain: Any, res: float,
) -> tuple[dict[int, BridgeMode], list[tuple[Any, BridgeMode]], set[int], list[str]]:
    """Step 9's one report per mode: each hump pair's mode (:func:`_hump_fit`, with its noise
    p-value :func:`humps.pair_false_alarm_probability`), the single-peak modes inside a fitted
    pair's response dropped (:func:`_inside_pair_responses`), then the estimates within
    :data:`DUPLICATE_MODE_BINS` of a preferred one (:func:`_one_report_per_mode`).

    Returns ``(mode_of, kept_pairs, duplicate_peaks, notes)``: the kept single-peak modes, the
    kept ``(pair, mode)`` and the peaks of the dropped single-peak estimates (still labelled
    ``bridge``: they are the kept mode's).
    """
    notes: list[str] = []
    n_band = band_bins(spec, band)
    pair_fits = [(h, _hump_fit(h, fit_spec, gain)) for h in pairs]
    pair_modes = [(h, replace(m_, noise_p_value=pair_false_alarm_probability(
                      h, n_band, 1.0 / spec.resolution_hz))) for h, (m_, _, _) in pair_fits]
    in_pairs = _inside_pair_responses(peaks, mode_of, pair_fits, res)
    kept_singles, kept_pairs = _one_report_per_mode(
        {i: m_ for i, m_ in mode_of.items() if i not in in_pairs}, pair_modes, res)
    # a dropped estimate's peaks keep their labels (bridge, hump): they are the kept mode's
    duplicate_peaks = set(mode_of) - set(kept_singles)
    dropped = len(duplicate_peaks) - len(in_pairs) + len(pair_modes) - len(kept_pairs)
    if dropped:
        notes.append(f"{dropped} mode estimate(s) within {DUPLICATE_MODE_BINS:g} bins of a "
                     "preferred one dropped: one mode, reported once")
    if in_pairs:
        notes.append(f"{len(in_pairs)} weaker single-peak mode(s) inside a fitted hump pair's "
                     "response dropped: a ripple of the pair's mode, reported once")
    return kept_singles, kept_pairs, duplicate_peaks, notes


def _labelled_peaks(peaks: list[Peak], labels: dict[int, tuple[str, int | None]],
                    mode_of: dict[int, BridgeMode], duplicate_peaks: set[int],
                    ) -> tuple[list[Peak], list[BridgeMode]]:
    """The peak table of steps 4-9 and step 9's single-peak modes: every peak with its label
    (``labels``; ``bridge`` for a single-peak mode's and a dropped duplicate's; the rest
    ``unknown``), and the modes of ``mode_of`` in peak order."""
    modes: list[BridgeMode] = []
    labelled: list[Peak] = []
    for i, p in enumerate(peaks):
        if i in labels:
            lab, harm = labels[i]
            labelled.append(replace(p, label=lab, harmonic=harm))
        elif i in mode_of:
            labelled.append(replace(p, label="bridge"))
            modes.append(mode_of[i])
        elif i in duplicate_peaks:
            labelled.append(replace(p, label="bridge"))
        else:
            labelled.append(p)
    return labelled, modes


def _resonant_modes(rec: Recording, lines: list[tuple[float, float]],
                    pacing: PacingEstimate | None, peaks: list[Peak], modes: list[BridgeMode],
                    half: float, activity: str | None, speed: float | None, span: float | None,
                    mass: float | None, resonant_lines: bool, body_filter: bool,
                    ) -> tuple[list[BridgeMode], list[str]]:
    """Step 5c: the modes found inside the blank of a walker's regressed pacing lines
    (:func:`_resonant_line_modes`, through the walking body's transmissibility with
    ``body_filter``) and their notes; ``[]`` unless the record is one crossing of a moving
    sensor (at most :data:`MAX_BLIND_CROSSING_S`, and within 10 % of span / speed where both
    are given) and step 5b regressed lines out."""
    notes: list[str] = []
    # a walker's record that is one crossing (the resonance model's envelope is sin(pi t / T))
    crossing_record = (resonant_lines and pacing is not None and activity not in FIXED_SENSOR
                       and rec.duration_s <= MAX_BLIND_CROSSING_S
                       and (speed is None or span is None
                            or abs(span / speed - rec.duration_s) <= 0.1 * rec.duration_s))
    if not (crossing_record and lines):
        return [], notes
    body = None
    if body_filter:
        try:
            body = walking_pedestrian(mass if mass is not None else TYPICAL_BODY_MASS_KG,
                                      pacing.pacing_hz)
        except InputError:
            body = None
    return _resonant_line_modes(rec, lines, pacing.pacing_hz, peaks, modes, half,
                                notes, body), notes


def _with_noise_p_values(modes: list[BridgeMode], spec: Spectrum, band: tuple[float, float],
                         widened: bool = False, gait: bool = False) -> list[BridgeMode]:
    """``modes`` in frequency order, each with its noise p-value: a single peak's from its SNR
    (:func:`peaks.false_alarm_probability` over the band's independent bins); a hump pair's
    and a resonant line's carry their own. ``widened``: SNRs over the widened floor.
    ``gait``: a record of the walker's own gait, where each p-value is at least
    :func:`gait_noise.gait_p_value` of the mode's SNR over the ``band`` (the share of real
    walking crossings that hold a gait or phone artefact that strong)."""
    n_band = band_bins(spec, band)
    out = []
    for m_ in modes:
        snr_db = 20.0 * np.log10(m_.snr) if m_.snr > 0 else float("-inf")
        p = m_.noise_p_value
        if p is None:
            p = false_alarm_probability(snr_db, n_band, 1.0 / spec.resolution_hz, widened)
        if gait:
            p = max(p, gait_p_value(snr_db, band_hz=band))
        out.append(m_ if p == m_.noise_p_value else replace(m_, noise_p_value=p))
    return sorted(out, key=lambda m_: m_.frequency_hz)


def _close_modes_note(modes: list[BridgeMode]) -> str | None:
    """Step 6's caveat for a walker's record: a note naming the modes (in frequency order) within
    :data:`CLOSE_MODES_REL` of the one below, which a moving sensor can show twice; ``None``
    without such a pair."""
    close = [(a.frequency_hz, b.frequency_hz) for a, b in zip(modes[:-1], modes[1:], strict=True)
             if b.frequency_hz <= a.frequency_hz * (1.0 + CLOSE_MODES_REL)]
    if not close:
        return None
    pairs_text = ", ".join(f"{lo:.3f} and {hi:.3f} Hz ({100 * (hi / lo - 1):.1f} % apart)"
                           for lo, hi in close)
    return (f"modes {pairs_text}: on a walker's record one mode can show twice (hump "
            "pairs, a fitted cluster, a ripple beyond a pair's reach); both are "
            "reported, as a bridge may have close modes: a standing record or many "
            "crossings combined tell them apart")


def _empty_bridge(modes: list[BridgeMode], activity: str | None, pacing: PacingEstimate | None,
                  mass: float | None, position: float | None, span: float | None,
                  mb: float | None,
                  ) -> tuple[list[BridgeMode], tuple[float, ...] | None, list[str]]:
    """Step 10: ``(modes, empty, notes)``, the modes with their empty-bridge frequency and its
    uncertainty where the hints allow one, those frequencies (``None`` without), and a note
    on the model used or what is missing.

    A standing or jumping person: the paper's standing body model with the mass, position,
    span and bridge mass (:func:`added_mass.empty_bridge_frequency_hz`), or a prior for an
    unknown mass or position (:func:`added_mass.prior_empty_bridge_frequency_hz`); a walker:
    the walking body at the pacing rate, phi^2 averaged over the crossing; a deck sensor: the
    identified frequencies themselves. Mode number = rank. A position off the span is an
    :class:`InputError`.
    """
    notes: list[str] = []
    empty: tuple[float, ...] | None = None
    fixed_person = activity in ("standing", "jumping")
    if fixed_person and None not in (position, span) and not 0.0 <= position <= span:
        raise InputError(f"position {position} m is off the {span} m span")
    if modes and fixed_person and None not in (mass, position, span, mb):
        est = [
            empty_bridge_frequency_hz(m_.frequency_hz, pedestrian_mass_kg=mass, position_m=position,
                                      span_m=span, bridge_mass_per_length_kgm=mb, mode=n + 1)
            for n, m_ in enumerate(modes)
        ]
        modes = [replace(m_, empty_bridge_frequency_hz=e,
                         empty_bridge_uncertainty_hz=m_.uncertainty_hz * e / m_.frequency_hz)
                 for m_, e in zip(modes, est, strict=True)]
        empty = tuple(est)
        notes.append("empty-bridge estimate: paper's standing body model, sine modes, "
                     "mode number = rank")
    elif modes and fixed_person and None not in (span, mb):
        # mass or position unknown: a prior stands in for it, its spread goes into the
        # estimate's uncertainty
        prior = []
        for n, m_ in enumerate(modes):
            phi2 = (None if position is None
                    else float(np.sin((n + 1) * np.pi * position / span)) ** 2)
            e, sd = prior_empty_bridge_frequency_hz(
                m_.frequency_hz, modal_mass_kg=uniform_modal_mass_kg(mb, span),
                pedestrian_mass_kg=mass, phi_squared=phi2, mode=n + 1)
            prior.append(replace(m_, empty_bridge_frequency_hz=e, empty_bridge_uncertainty_hz=float(
                np.hypot(m_.uncertainty_hz * e / m_.frequency_hz, sd))))
        modes = prior
        empty = tuple(m_.empty_bridge_frequency_hz for m_ in modes)
        (m_lo, m_hi), (x_lo, x_hi) = PERSON_MASS_RANGE_KG, PERSON_POSITION_RANGE
        used = [text for text, v in (
            (f"the mass ({m_lo:g}-{m_hi:g} kg)", mass),
            (f"the position ({100 * x_lo:g}-{100 * x_hi:g} % of the span from a support)",
             position)) if v is None]
        notes.append("empty-bridge estimate with a prior for " + " and ".join(used)
                     + ", its spread in empty_bridge_uncertainty_hz; paper's standing body "
                     "model, sine modes, mode number = rank")
    elif (modes and activity == "walking" and pacing is not None
          and None not in (mass, span, mb)):
        try:
            body = walking_pedestrian(mass, pacing.pacing_hz)
        except InputError:
            body = None
        if body is not None:
            est = [
                empty_bridge_frequency_hz(m_.frequency_hz, pedestrian_mass_kg=mass, position_m=0.0,
                                          span_m=span, bridge_mass_per_length_kgm=mb, mode=n + 1,
                                          pedestrian=body, phi_squared=CROSSING_PHI_SQUARED)
                for n, m_ in enumerate(modes)
            ]
            modes = [replace(m_, empty_bridge_frequency_hz=e,
                             empty_bridge_uncertainty_hz=m_.uncertainty_hz * e / m_.frequency_hz)
                     for m_, e in zip(modes, est, strict=True)]
            empty = tuple(est)
            notes.append("empty-bridge estimate: paper's walking body model at the pacing rate, "
                         "phi^2 averaged over the crossing (3/4), mode number = rank")
    elif modes and activity == "deck":
        empty = tuple(m_.frequency_hz for m_ in modes)
        modes = [replace(m_, empty_bridge_frequency_hz=m_.frequency_hz,
                         empty_bridge_uncertainty_hz=m_.uncertainty_hz) for m_ in modes]
        ignored = " (the given pedestrian mass/position do not apply)" if (
            mass is not None or position is not None) else ""
        notes.append("empty-bridge estimate: a sensor on the deck adds no body mass, so it is "
                     "the identified frequencies (other people on the span still lower them)"
                     + ignored)
    elif modes and fixed_person:
        # span_m=, bridge_mass_per_length_kgm= or both (with both, the prior's branch above)
        missing: list[object] = [Parameter(n) for n, v in (
            ("span_m", span), ("bridge_mass_per_length_kgm", mb)) if v is None]
        if len(missing) == 2:
            missing.insert(1, " and ")
        notes.append(Message("no empty-bridge estimate: missing ", *missing))
    return modes, empty, notes


def _own_gait_note(gait_mps2: float, rms_mps2: float, beside_line: float,
                   any_mode: bool) -> str | Message:
    """Step 4's note for a record of the walker's own gait motion (:func:`_own_gait`), with a
    warning on the modes reported (``any_mode``)."""
    note = (f"the strongest pacing line reads {gait_mps2:.1f} m/s2 and the record "
            f"{rms_mps2:.1f} m/s2 RMS ({beside_line:.2f} beside its strongest line): the walker's "
            "own gait motion, not a bridge's forced response; every multiple of f_p/2 up to "
            "25 Hz was blanked")
    if not any_mode:
        return note
    return Message(note, ". Even so, most modes reported from such records are gait or phone "
                   "artefacts (on 400 real walks over a simulated bridge: 173 of 185), so each "
                   "mode's p-value is at least the share of those walks that held an artefact "
                   "as strong; a record made standing, or many crossings combined (", _CROWD,
                   "), can show the bridge")
