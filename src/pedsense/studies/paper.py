"""The paper's parameters, published numbers and statements, in one place.

Everything here is *quoted* from the specification (paper §3-§4, Tables 1-3)
so studies and the report can put a computed result beside the paper's. Nothing
here is computed; studies never compare their output against these constants
as if they were truth (truth comes from the model, see ``Simulation.truth``).
"""

from __future__ import annotations

from typing import Any

from pedsense.model.bridge import PAPER_BRIDGE

#: §3.1 footbridge: span, EI, mass per length, elements (:data:`pedsense.model.bridge.PAPER_BRIDGE`)
BRIDGE: dict[str, Any] = dict(PAPER_BRIDGE)
PEDESTRIAN_MASS_KG = 60.0
POSITION_M = 9.9
SAMPLE_RATE_HZ = 100.0
DURATION_S = 22.0
AMBIENT_STD_N = 1.0

#: Table 3: identified frequencies (Hz) per scenario
TABLE3_HZ: dict[str, tuple[float, float, float]] = {
    "standing": (3.545, 14.318, 32.227),
    "jumping": (3.545, 14.318, 32.227),
    "walking": (3.544, 14.357, 32.235),
}
#: Table 3 errors (%) as printed
TABLE3_ERROR_PCT: dict[str, tuple[float, float, float]] = {
    "standing": (1.34, 0.38, 0.39),
    "jumping": (1.34, 0.38, 0.39),
    "walking": (1.36, 0.11, 0.36),
}

#: §3.1 standing pedestrian natural frequency (Hz)
STANDING_PEDESTRIAN_HZ = 5.741

#: §4.4 stiffness cases: EI, activity, the paper's f_b1..f_b3
STIFFNESS_CASES: dict[int, dict[str, Any]] = {
    1: {"ei": 3.548e9, "activity": "standing", "paper_hz": (5.741, 22.965, 51.693),
        "coincides_with": "standing pedestrian frequency 5.741 Hz"},
    2: {"ei": 3.548e9, "activity": "jumping", "paper_hz": (5.741, 22.965, 51.693),
        "coincides_with": "standing (jumping) pedestrian frequency 5.741 Hz"},
    3: {"ei": 8.711e8, "activity": "walking", "paper_hz": (2.845, 11.379, 25.614),
        "coincides_with": "walking pedestrian frequency 2.845 Hz"},
    4: {"ei": 4.307e8, "activity": "walking", "paper_hz": (2.000, 8.001, 18.010),
        "coincides_with": "pacing frequency 2.0 Hz"},
}

#: §4.2 walking speed result
JOG_IDENTIFIED_FB1_HZ = 3.4965

#: The paper's statement for each study (paraphrased, with the figure it refers to).
STATEMENTS: dict[str, str] = {
    "table3": (
        "Table 3: from 22 s of pedestrian response the first three bridge frequencies are "
        "identified within 2 %: standing and jumping 3.545 / 14.318 / 32.227 Hz, walking "
        "3.544 / 14.357 / 32.235 Hz (true 3.593 / 14.373 / 32.353 Hz)."
    ),
    "fig4": (
        "Fig. 4: under ambient excitation the first three bridge frequencies are visible in "
        "both bridge and standing-pedestrian spectra; f_b1 is larger in the pedestrian "
        "spectrum, f_b2 and f_b3 smaller (a weak low-pass filter); the pedestrian's own "
        "5.741 Hz does not appear."
    ),
    "fig5": (
        "Fig. 5: reducing the pedestrian damping c̄/c makes a resonance peak emerge at the "
        "pedestrian frequency f_ps while the amplitude at f_b1 stays nearly unchanged."
    ),
    "fig7": (
        "Fig. 7: a single jump increases the vibration amplitude; the pedestrian's response "
        "is slightly larger than the bridge's."
    ),
    "fig8": (
        "Fig. 8: compared with standing, the spectral amplitude at f_b1 increases "
        "significantly while f_b2 and f_b3 stay nearly unchanged; attenuation above 10 Hz."
    ),
    "fig9": (
        "Fig. 9: f_b1 amplitude increases as the jump moves towards midspan; at x = 16.5 m "
        "(node of mode 2) the second frequency cannot be identified."
    ),
    "fig11": (
        "Fig. 11: the walking force (Eq. 4, f_p = 2 Hz, 3 harmonics) has spectral lines at "
        "2, 4 and 6 Hz."
    ),
    "fig12": (
        "Fig. 12: the excitation at x = 9.9 m peaks at 6.604 s, when the walker is there; it "
        "is nearly zero for 0-4.4 s and 8.8-22 s, and smaller than the jumping force."
    ),
    "fig13": (
        "Fig. 13: the walker's spectrum shows the pacing harmonics 2/4/6 Hz above the bridge "
        "peaks; f_b2 and f_b3 show a camel hump, two peaks at f_n ± n v/(2L) around a trough."
    ),
    "fig14": (
        "Fig. 14: standing/jumping at 9.9 m: amplitudes at f_b1 and f_b3 increase with mass, "
        "f_b2 decreases; at 13.2 m no consistent trend; walking: heavier pedestrians give "
        "larger amplitudes at pacing and bridge frequencies. Mass has a minor influence on "
        "identification."
    ),
    "fig15": (
        "Fig. 15: at 1.1 m/s (f_p = 1.7 Hz) the 2nd harmonic 3.4 Hz masks f_b1; faster "
        "gaits separate f_b1 from the harmonics but widen the camel hump and coarsen the "
        "resolution, lowering the identification accuracy (conclusion v); at 3.3 m/s f_b1 is "
        "identified as 3.4965 Hz (about 0.1 Hz low)."
    ),
    "fig16": (
        "Fig. 16: with 2 % noise the signal keeps its shape; at 20 % it becomes irregular."
    ),
    "fig17": (
        "Fig. 17: noise adds spurious peaks without changing the bridge peaks; standing: f_b3 "
        "is lost at 20 %, f_b1 and f_b2 remain; jumping: f_b3 becomes unidentifiable; "
        "walking: f_b2 and f_b3 are lost, pacing and f_b1 remain."
    ),
    "fig18": (
        "Fig. 18: coincidence of f_b1 with the pedestrian frequency (cases 1-3) does not "
        "hinder identification; f_b3 = 51.693 Hz is above Nyquist; coincidence with the "
        "pacing rate (case 4) amplifies f_b1 but makes it hard to separate from the pacing "
        "line; higher modes remain with camel humps."
    ),
    "fig19": (
        "Fig. 19: higher damping lowers the amplitudes of all bridge peaks; the walking "
        "pacing peaks are unaffected; at ξ = 5 % f_b1 of the walker becomes unidentifiable."
    ),
}
