"""The canonical result types of identification: :class:`Spectrum`, :class:`Peak`, :class:`Identification`.

All frozen dataclasses, SI units (Hz, m/s^2). ``Identification.to_dict()`` is the
JSON contract of ``pedsense identify --json``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

PeakLabel = Literal["bridge", "pacing", "hump", "pedestrian", "unknown"]
SpectrumKind = Literal["amplitude", "psd"]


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
        The pacing harmonic number k for ``pacing`` peaks, the mode order n of a
        hump pair (when known) for ``hump`` peaks, else ``None``.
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
    lines tried (``identify.RESONANCE_FALSE_RATE``); ``None`` where not computed. ``empty_bridge_uncertainty_hz``: one sigma of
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
