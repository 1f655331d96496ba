"""The canonical result types of identification: :class:`Spectrum`, :class:`Peak`, :class:`Identification`.

All frozen dataclasses, SI units (Hz, m/s^2). ``Identification.to_dict()`` is the
JSON contract of ``pedsense identify --json``; ``Identification.from_dict()`` reads it back
(without the spectrum, which the JSON does not hold).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, get_args

import numpy as np

from pedsense.errors import InputError
from pedsense.recordings.recording import ACTIVITIES

PeakLabel = Literal["bridge", "pacing", "hump", "pedestrian", "unknown"]
SpectrumKind = Literal["amplitude", "psd"]
ModeSource = Literal["peak", "response-fit", "hump-pair", "resonant-line"]

PEAK_KEYS: tuple[str, ...] = ("frequency_hz", "amplitude", "snr", "label", "uncertainty_hz",
                              "prominence_db", "bin_frequency_hz", "harmonic")
MODE_KEYS: tuple[str, ...] = ("frequency_hz", "uncertainty_hz", "snr", "source", "bin_frequency_hz",
                              "empty_bridge_frequency_hz", "noise_p_value",
                              "empty_bridge_uncertainty_hz")
#: The keys of :meth:`Identification.to_dict` (the JSON of ``pedsense identify --json``).
IDENTIFICATION_KEYS: tuple[str, ...] = (
    "bridge_frequencies_hz", "pacing_hz", "resolution_hz", "peaks", "empty_bridge_frequencies_hz",
    "modes", "band_hz", "notes", "bridge_threshold_db", "analysed_s", "regressed_pacing_hz",
    "activity")


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A one-sided spectrum of a vertical acceleration record.

    Attributes
    ----------
    frequency_hz
        Bin frequencies, ascending, from 0 Hz to the Nyquist frequency.
    amplitude
        ``kind == "amplitude"``: amplitude spectrum in m/s^2, scaled so that a
        sinusoid of amplitude A centred on a bin reads A (window gain corrected).
        ``kind == "psd"``: power spectral density in (m/s^2)^2/Hz (Welch).
    resolution_hz
        The frequency resolution the record supports, 1/T for an FFT of a record
        of length T (the segment length for Welch). Zero padding does not change it.
    bin_spacing_hz
        Spacing of ``frequency_hz`` (smaller than ``resolution_hz`` when zero padded).
    kind
        ``"amplitude"`` or ``"psd"``.
    window
        Window name (``"hann"``, ``"boxcar"``, ...).
    sample_rate_hz, n_samples
        Of the analysed record.
    """

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    resolution_hz: float
    bin_spacing_hz: float
    kind: SpectrumKind
    window: str
    sample_rate_hz: float
    n_samples: int

    def __post_init__(self) -> None:
        f = np.ascontiguousarray(self.frequency_hz, dtype=float)
        a = np.ascontiguousarray(self.amplitude, dtype=float)
        f.setflags(write=False)
        a.setflags(write=False)
        object.__setattr__(self, "frequency_hz", f)
        object.__setattr__(self, "amplitude", a)

    @property
    def nyquist_hz(self) -> float:
        return 0.5 * self.sample_rate_hz

    def __repr__(self) -> str:
        return (
            f"Spectrum({self.kind}, {self.frequency_hz.size} bins, "
            f"resolution {self.resolution_hz:.4g} Hz, window={self.window})"
        )


@dataclass(frozen=True)
class Peak:
    """One spectral peak.

    Attributes
    ----------
    frequency_hz
        Sub-bin estimate (log-parabolic interpolation).
    amplitude
        Interpolated spectrum value at ``frequency_hz`` (same unit as the spectrum).
    snr
        Peak amplitude over the local noise floor (running median), a linear ratio
        (``snr_db = 20 log10 snr`` for amplitude spectra).
    label
        ``bridge``, ``pacing`` (k * f_p of a walker or jumper), ``hump`` (one side of
        a camel-hump pair; the pair's midpoint is the bridge frequency),
        ``pedestrian`` (the pedestrian's own body resonance) or ``unknown``.
    uncertainty_hz
        One-sigma estimate of the frequency error (noise propagation through the
        interpolation plus its bias bound; see docs/identification.md).
    prominence_db
        Topographic prominence of the peak on the dB spectrum.
    bin_frequency_hz
        Frequency of the spectral maximum bin (the paper's FFT-bin estimate).
    harmonic
        The pacing harmonic number k for ``pacing`` peaks (0 for a peak labelled a stride
        line, an odd multiple of half the cadence, where those are blanked), the mode order n
        of a hump pair (when known) for ``hump`` peaks, else ``None``.
    """

    frequency_hz: float
    amplitude: float
    snr: float
    label: PeakLabel = "unknown"
    uncertainty_hz: float = float("nan")
    prominence_db: float = float("nan")
    bin_frequency_hz: float = float("nan")
    harmonic: int | None = None

    @property
    def snr_db(self) -> float:
        return float(20.0 * np.log10(self.snr)) if self.snr > 0 else float("-inf")

    def to_dict(self) -> dict[str, Any]:
        return {
            "frequency_hz": float(self.frequency_hz),
            "amplitude": float(self.amplitude),
            "snr": float(self.snr),
            "label": self.label,
            "uncertainty_hz": float(self.uncertainty_hz),
            "prominence_db": float(self.prominence_db),
            "bin_frequency_hz": float(self.bin_frequency_hz),
            "harmonic": self.harmonic,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str = "peak") -> Peak:
        """The peak of a :meth:`to_dict` dict; a malformed one is an :class:`InputError` naming
        the key (``source`` starts the message)."""
        return _peak(_Reader(source), d, "")


@dataclass(frozen=True)
class BridgeMode:
    """One identified bridge frequency and where it came from.

    ``source`` is ``"peak"`` (a single spectral peak, log-parabola),
    ``"response-fit"`` (a random-response cluster, single-mode envelope fitted to
    it) or ``"hump-pair"`` (the two camel humps f_n -+ n v/(2L) of a moving sensor: a
    split single-mode fit around their midpoint, or the midpoint where that fit fails) or
    ``"resonant-line"`` (a walker's pacing line in which a mode builds up over the crossing,
    :mod:`pedsense.signal.resonance`; ``bin_frequency_hz`` is then the line's frequency).
    ``noise_p_value``: the probability that white noise at the local floor puts a
    peak as strong as this one somewhere in the analysed band
    (:func:`pedsense.signal.peaks.false_alarm_probability`); for a hump pair, a pair as
    strong (:func:`pedsense.signal.humps.pair_false_alarm_probability`); for a resonant
    line, that the line fit's rule passes on a line with no mode in its blank, over the
    lines tried (``identify.RESONANCE_FALSE_RATE``); in a record of the walker's own gait, at
    least the share of real walks that held a gait or phone artefact as strong
    (:func:`pedsense.signal.gait_noise.gait_p_value`); ``None`` where not computed. ``empty_bridge_uncertainty_hz``: one sigma of
    ``empty_bridge_frequency_hz`` (the measurement's, scaled; where a prior stood in for
    the pedestrian's unknown mass or position, its spread added in quadrature).
    """

    frequency_hz: float
    uncertainty_hz: float
    snr: float
    source: Literal["peak", "response-fit", "hump-pair", "resonant-line"]
    bin_frequency_hz: float = float("nan")
    empty_bridge_frequency_hz: float | None = None
    noise_p_value: float | None = None
    empty_bridge_uncertainty_hz: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "frequency_hz": float(self.frequency_hz),
            "uncertainty_hz": float(self.uncertainty_hz),
            "snr": float(self.snr),
            "source": self.source,
            "bin_frequency_hz": float(self.bin_frequency_hz),
            "empty_bridge_frequency_hz": (
                None if self.empty_bridge_frequency_hz is None
                else float(self.empty_bridge_frequency_hz)
            ),
            "noise_p_value": None if self.noise_p_value is None else float(self.noise_p_value),
            "empty_bridge_uncertainty_hz": (
                None if self.empty_bridge_uncertainty_hz is None
                else float(self.empty_bridge_uncertainty_hz)
            ),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str = "mode") -> BridgeMode:
        """The mode of a :meth:`to_dict` dict; a malformed one is an :class:`InputError` naming
        the key (``source`` starts the message)."""
        return _mode(_Reader(source), d, "")


@dataclass(frozen=True)
class Identification:
    """What identification found in one recording.

    Attributes
    ----------
    bridge_frequencies_hz
        Identified bridge frequencies (coupled, as measured), ascending.
    pacing_hz
        Estimated pacing (or jumping) rate, ``None`` when no harmonic comb is present.
    resolution_hz
        Frequency resolution of the analysed spectrum (1/T).
    peaks
        Every detected peak in the band, ascending in frequency, labelled.
    empty_bridge_frequencies_hz
        Estimated frequencies of the bridge without the pedestrian's mass (same
        order as ``bridge_frequencies_hz``), when mass, position and bridge mass
        are known, or the identified frequencies for a ``deck`` sensor (no body);
        else ``None``.
    modes
        One :class:`BridgeMode` per bridge frequency (source, uncertainty).
    band_hz
        The analysed band.
    notes
        Human-readable remarks (what was assumed, what was skipped).
    spectrum
        The analysed spectrum (not serialised).
    noise_floor
        The running-median noise floor of ``spectrum`` that peaks were judged against (same
        bins; not serialised).
    bridge_threshold_db
        The SNR over ``noise_floor`` a bridge peak needed (``min_bridge_snr_db``, raised for
        long records); ``None`` where not computed.
    analysed_s
        ``(first, last)`` sample time (s, on the record's clock) of the part analysed: the
        longest segment, without exactly still ends or, for a standing, jumping or deck record,
        the seconds the phone moved; ``None`` where not computed.
    regressed_pacing_hz
        The pacing lines regressed out of the record before the bridge search (Hz; empty if
        none): ``spectrum`` is then the residual's, and the pacing peaks keep the original
        spectrum's amplitudes.
    activity
        The activity identification assumed: the ``activity`` hint or the recording's
        metadata, ``None`` when blind.
    """

    bridge_frequencies_hz: tuple[float, ...]
    pacing_hz: float | None
    resolution_hz: float
    peaks: tuple[Peak, ...]
    empty_bridge_frequencies_hz: tuple[float, ...] | None = None
    modes: tuple[BridgeMode, ...] = ()
    band_hz: tuple[float, float] = (float("nan"), float("nan"))
    notes: tuple[str, ...] = ()
    spectrum: Spectrum | None = field(default=None, repr=False, compare=False)
    noise_floor: np.ndarray | None = field(default=None, repr=False, compare=False)
    bridge_threshold_db: float | None = None
    analysed_s: tuple[float, float] | None = None
    regressed_pacing_hz: tuple[float, ...] = ()
    activity: str | None = None

    @property
    def walker_record(self) -> bool:
        """Whether the record was read as a walker's phone: declared walking, or blind with a
        pacing comb (then the walker's body filter and camel humps apply)."""
        return self.activity == "walking" or (self.activity is None and self.pacing_hz is not None)

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract (plus extra keys ``empty_bridge_frequencies_hz``, ``modes``, ``band_hz``,
        ``notes``, ``bridge_threshold_db``, ``analysed_s``, ``regressed_pacing_hz``,
        ``activity``)."""
        return {
            "bridge_frequencies_hz": [float(f) for f in self.bridge_frequencies_hz],
            "pacing_hz": None if self.pacing_hz is None else float(self.pacing_hz),
            "resolution_hz": float(self.resolution_hz),
            "peaks": [p.to_dict() for p in self.peaks],
            "empty_bridge_frequencies_hz": (
                None if self.empty_bridge_frequencies_hz is None
                else [float(f) for f in self.empty_bridge_frequencies_hz]
            ),
            "modes": [m.to_dict() for m in self.modes],
            # 12 significant digits: the default upper edge, 90 % of a Nyquist estimated from
            # the timestamps, read 45.00000000000096 Hz for a 100 Hz record
            "band_hz": [float(f"{float(b):.12g}") for b in self.band_hz],
            "notes": list(self.notes),
            "bridge_threshold_db": (None if self.bridge_threshold_db is None
                                    else float(self.bridge_threshold_db)),
            "analysed_s": (None if self.analysed_s is None
                           else [float(self.analysed_s[0]), float(self.analysed_s[1])]),
            "regressed_pacing_hz": [float(f) for f in self.regressed_pacing_hz],
            "activity": self.activity,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str = "identification") -> Identification:
        """Rebuild an identification from its :meth:`to_dict` dict (``pedsense identify --json``,
        read with ``json.load``): ``Identification.from_dict(i.to_dict()).to_dict() ==
        i.to_dict()``.

        The JSON holds no spectrum, so the rebuilt object has ``spectrum=None`` and
        ``noise_floor=None``: everything else (frequencies, modes, peaks, notes, ...) is there,
        and the crowd layer (:func:`pedsense.crowd.consensus_from_identifications`,
        :func:`pedsense.crowd.peak_records`) takes it as it takes the original.

        Every key of :data:`IDENTIFICATION_KEYS` (and of each peak and mode) must be present
        and no other; a missing or unknown key, a value of the wrong type, a NaN where the
        contract has a number (NaN, "unknown", is allowed only where the types default to it or
        copy such a value: ``band_hz``, the peaks' ``uncertainty_hz``, ``prominence_db`` and
        ``bin_frequency_hz``, the modes' ``uncertainty_hz`` and ``bin_frequency_hz``), bridge
        frequencies not ascending, or modes (and empty-bridge frequencies) not one per bridge
        frequency is a one-line :class:`InputError`
        naming the key, e.g. ``identification: peaks[2].snr: expected a number, got 'high'``
        (``source``, such as the file name, starts the message).
        """
        return _identification(_Reader(source), d)


# --- reading the JSON back (``from_dict``) ----------------------------------------------------
# Every complaint is one InputError line: "<source>: <key path>: <what is wrong>".


def _shown(v: Any) -> str:
    if isinstance(v, Mapping):
        return "an object"
    if isinstance(v, list | tuple):
        return "a list"
    text = "null" if v is None else repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source

    def bad(self, path: str, why: str) -> InputError:
        return InputError(f"{self.source}: {path}: {why}" if path else f"{self.source}: {why}")

    def fields(self, d: Any, path: str, keys: tuple[str, ...]) -> Mapping[str, Any]:
        if not isinstance(d, Mapping):
            raise self.bad(path, f"expected a JSON object (a dict), got {_shown(d)}")
        for k in keys:
            if k not in d:
                raise self.bad(_join(path, k), "missing key")
        for k in d:
            if k not in keys:
                near = difflib.get_close_matches(str(k), keys, n=1)
                hint = f"; did you mean {near[0]}?" if near else ""
                raise self.bad(_join(path, str(k)), f"unknown key{hint}")
        return d

    def number(self, v: Any, path: str, *, nan: bool = False, inf: bool = False,
               low: float | None = None, above: bool = False, high: float | None = None) -> float:
        """``v`` as a float: not a bool or string; NaN only if ``nan``, +-inf only if ``inf``;
        at least ``low`` (greater than it if ``above``), at most ``high``."""
        if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
            raise self.bad(path, f"expected a number, got {_shown(v)}")
        try:
            x = float(v)
        except OverflowError:
            raise self.bad(path, f"number out of range: {_shown(v)}") from None
        if math.isnan(x):
            if nan:
                return x
            raise self.bad(path, "NaN is not allowed here")
        if math.isinf(x) and not inf:
            raise self.bad(path, f"must be finite, got {x}")
        if low is not None and (x <= low if above else x < low):
            raise self.bad(path, f"must be {'>' if above else '>='} {low:g}, got {x!r}")
        if high is not None and x > high:
            raise self.bad(path, f"must be <= {high:g}, got {x!r}")
        return x

    def optional(self, v: Any, path: str, **kw: Any) -> float | None:
        return None if v is None else self.number(v, path, **kw)

    def array(self, v: Any, path: str, size: int | None = None) -> list[Any]:
        if not isinstance(v, list | tuple):
            raise self.bad(path, f"expected a list, got {_shown(v)}")
        if size is not None and len(v) != size:
            raise self.bad(path, f"expected {size} entries, got {len(v)}")
        return list(v)

    def numbers(self, v: Any, path: str, size: int | None = None, **kw: Any) -> tuple[float, ...]:
        return tuple(self.number(x, f"{path}[{i}]", **kw)
                     for i, x in enumerate(self.array(v, path, size)))

    def choice(self, v: Any, path: str, allowed: tuple[str, ...]) -> str:
        if not isinstance(v, str) or v not in allowed:
            raise self.bad(path, f"must be one of {', '.join(allowed)}, got {_shown(v)}")
        return v


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _ascending(r: _Reader, values: tuple[float, ...], path: str) -> None:
    for i in range(1, len(values)):
        if values[i] < values[i - 1]:
            raise r.bad(f"{path}[{i}]", f"must be ascending, got {values[i]!r} after "
                                        f"{values[i - 1]!r}")


def _peak(r: _Reader, d: Any, path: str) -> Peak:
    d = r.fields(d, path, PEAK_KEYS)
    harmonic = d["harmonic"]
    # 0: a pacing peak nearer a stride line (an odd multiple of half the cadence) than line k
    if harmonic is not None and (isinstance(harmonic, bool)
                                 or not isinstance(harmonic, int | np.integer) or harmonic < 0):
        raise r.bad(_join(path, "harmonic"),
                    f"expected null or a whole number >= 0, got {_shown(harmonic)}")
    return Peak(
        frequency_hz=r.number(d["frequency_hz"], _join(path, "frequency_hz"), low=0.0),
        amplitude=r.number(d["amplitude"], _join(path, "amplitude"), low=0.0),
        snr=r.number(d["snr"], _join(path, "snr"), low=0.0, inf=True),
        label=r.choice(d["label"], _join(path, "label"), get_args(PeakLabel)),  # type: ignore[arg-type]
        uncertainty_hz=r.number(d["uncertainty_hz"], _join(path, "uncertainty_hz"), nan=True,
                                inf=True, low=0.0),
        prominence_db=r.number(d["prominence_db"], _join(path, "prominence_db"), nan=True, inf=True),
        bin_frequency_hz=r.number(d["bin_frequency_hz"], _join(path, "bin_frequency_hz"), nan=True,
                                  low=0.0),
        harmonic=None if harmonic is None else int(harmonic),
    )


def _mode(r: _Reader, d: Any, path: str) -> BridgeMode:
    d = r.fields(d, path, MODE_KEYS)
    return BridgeMode(
        frequency_hz=r.number(d["frequency_hz"], _join(path, "frequency_hz"), low=0.0, above=True),
        # a "peak" mode takes its peak's uncertainty, which may be NaN (unknown)
        uncertainty_hz=r.number(d["uncertainty_hz"], _join(path, "uncertainty_hz"), nan=True,
                                inf=True, low=0.0),
        snr=r.number(d["snr"], _join(path, "snr"), low=0.0, inf=True),
        source=r.choice(d["source"], _join(path, "source"), get_args(ModeSource)),  # type: ignore[arg-type]
        bin_frequency_hz=r.number(d["bin_frequency_hz"], _join(path, "bin_frequency_hz"), nan=True,
                                  low=0.0),
        empty_bridge_frequency_hz=r.optional(d["empty_bridge_frequency_hz"],
                                             _join(path, "empty_bridge_frequency_hz"), low=0.0,
                                             above=True),
        noise_p_value=r.optional(d["noise_p_value"], _join(path, "noise_p_value"), low=0.0,
                                 high=1.0),
        empty_bridge_uncertainty_hz=r.optional(d["empty_bridge_uncertainty_hz"],
                                               _join(path, "empty_bridge_uncertainty_hz"),
                                               inf=True, low=0.0),
    )


def _identification(r: _Reader, d: Any) -> Identification:
    d = r.fields(d, "", IDENTIFICATION_KEYS)
    freqs = r.numbers(d["bridge_frequencies_hz"], "bridge_frequencies_hz", low=0.0, above=True)
    _ascending(r, freqs, "bridge_frequencies_hz")
    peaks = tuple(_peak(r, p, f"peaks[{i}]") for i, p in enumerate(r.array(d["peaks"], "peaks")))
    modes = tuple(_mode(r, m, f"modes[{i}]")
                  for i, m in enumerate(r.array(d["modes"], "modes", len(freqs))))
    for i, (m, f) in enumerate(zip(modes, freqs, strict=True)):
        # identify() lists each mode's frequency as bridge_frequencies_hz[i]
        if not math.isclose(m.frequency_hz, f, rel_tol=1e-9):
            raise r.bad(f"modes[{i}].frequency_hz", f"{m.frequency_hz!r} differs from "
                                                    f"bridge_frequencies_hz[{i}] {f!r}")
    empty = d["empty_bridge_frequencies_hz"]
    band = r.numbers(d["band_hz"], "band_hz", 2, nan=True, inf=True)
    if not (math.isnan(band[0]) or math.isnan(band[1])) and band[1] <= band[0]:
        raise r.bad("band_hz", f"[lo, hi] needs lo < hi, got {list(band)}")
    notes = r.array(d["notes"], "notes")
    for i, n in enumerate(notes):
        if not isinstance(n, str):
            raise r.bad(f"notes[{i}]", f"expected a string, got {_shown(n)}")
    analysed = d["analysed_s"]
    if analysed is not None:
        analysed = r.numbers(analysed, "analysed_s", 2)
        if analysed[1] < analysed[0]:
            raise r.bad("analysed_s", f"[first, last] needs first <= last, got {list(analysed)}")
    activity = d["activity"]
    return Identification(
        bridge_frequencies_hz=freqs,
        pacing_hz=r.optional(d["pacing_hz"], "pacing_hz", low=0.0, above=True),
        resolution_hz=r.number(d["resolution_hz"], "resolution_hz", low=0.0, above=True),
        peaks=peaks,
        empty_bridge_frequencies_hz=(
            None if empty is None
            else r.numbers(empty, "empty_bridge_frequencies_hz", len(freqs), low=0.0, above=True)),
        modes=modes,
        band_hz=(band[0], band[1]),
        notes=tuple(notes),
        bridge_threshold_db=r.optional(d["bridge_threshold_db"], "bridge_threshold_db", inf=True),
        analysed_s=None if analysed is None else (analysed[0], analysed[1]),
        regressed_pacing_hz=r.numbers(d["regressed_pacing_hz"], "regressed_pacing_hz", low=0.0,
                                      above=True),
        activity=None if activity is None else r.choice(activity, "activity", ACTIVITIES),
    )
