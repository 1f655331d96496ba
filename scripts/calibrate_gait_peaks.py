"""Re-measure ``pedsense.signal.gait_noise.GAIT_FALSE_MODE_TABLE`` on real walks.

A record that ``identify`` reads as the walker's own gait motion (step 4,
``identify.GAIT_MOTION_MPS2`` / ``GAIT_RMS_MPS2``), or that moves at a gait's level without a
comb (``gait_noise.motion_beside_line_rms``), holds a broadband body motion that white noise does
not describe, so the white-noise p-value of its modes says nothing. This script measures what
such records do when no bridge mode is there to find.

Each crossing is a real rigid-ground walk from the Oxford step-counter DataSet
(``../shared/recordings/oxford-step-counter``; Oxford-step-counter/DataSet on GitHub, CC BY 4.0),
time-warped to a cadence of its own (0.88-1.30x) and started at a random offset, plus a
simulated crossing of the paper's bridge by a walker at that cadence (the crossings of
``scripts/real_gait_crowd.py``). Each is identified blind (no metadata, defaults). A mode more
than 3 % from every FE mode is a gait or phone artefact; for each SNR s of the grid the script
counts the crossings the gait's p-value applies to that hold an artefact of at least s dB, and
prints the table rows ``(s, (k + 1) / (n + 1))``: the conservative empirical chance that such a
crossing holds an artefact that strong.

``--holdout`` also rebuilds the table four times, each time from the crossings of three of
the four walks, and judges the crossings of the fourth with it (how often its artefacts, and
its records, get a p-value below 0.01 and 0.05; the true modes' p-values).

The shipped table was made with the defaults (seeds 0-9 x 40 crossings at 1 N ambient,
about 1 min on two cores).

    python scripts/calibrate_gait_peaks.py [--recordings DIR] [--seeds 0,...,9] [--holdout]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from real_gait_crowd import BRIDGE, CROSSINGS, FILES, crossing_record  # noqa: E402

GRID_DB = np.arange(12.0, 40.01, 1.0)
FALSE_REL = 0.03  # a mode this far from every FE mode is an artefact
TRUE_REL = 0.03


def crossing(args):
    """``(walk index, gait p applies?, [(snr dB, white-noise p, rel. distance to the nearest FE
    mode)], read as own gait?)`` of one blind crossing (:func:`real_gait_crowd.crossing_record`),
    or None where the simulation refused the cadence. The gait's p-value applies to a record
    read as own gait, and to one at a gait's level where no comb was found."""
    from pedsense.model import Footbridge
    from pedsense.signal import identify
    from pedsense.signal.gait_noise import GAIT_MOTION_BESIDE_LINE_RMS_MPS2, motion_beside_line_rms
    from pedsense.signal.spectrum import spectrum

    made = crossing_record(args)
    if made is None:
        return None
    k, rec = made
    # the white-noise p-values, not the gait's own (what the table is made to replace)
    ident = identify(rec, use_metadata=False, gait_p_values=False)
    own = any("own gait motion" in n for n in ident.notes)
    level = motion_beside_line_rms(rec, spectrum(rec)) >= GAIT_MOTION_BESIDE_LINE_RMS_MPS2
    fe = np.asarray(Footbridge(**BRIDGE).frequencies_hz[:8])
    modes = [(20.0 * np.log10(m.snr), m.noise_p_value,
              float(np.min(np.abs(m.frequency_hz / fe - 1)))) for m in ident.modes]
    return k, own or level, modes, own


def table(crossings) -> list[tuple[float, float]]:
    """``(s, (k + 1) / (n + 1))`` rows over :data:`GRID_DB` from the crossings the gait's p-value
    applies to."""
    own = [c for c in crossings if c is not None and c[1]]
    top = np.array([max((s for s, _, d in c[2] if d > FALSE_REL), default=-np.inf) for c in own])
    n = top.size
    return [(float(s), (int(np.sum(top >= s)) + 1) / (n + 1)) for s in GRID_DB]


def main() -> None:
    here = Path(__file__).resolve().parents[2] / "shared" / "recordings" / "oxford-step-counter"
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recordings", type=Path, default=here)
    ap.add_argument("--seeds", default="0,1,2,3,4,5,6,7,8,9")
    ap.add_argument("--ambient", type=float, default=1.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--holdout", action="store_true",
                    help="also judge each walk's crossings with a table made from the other three")
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    with tempfile.TemporaryDirectory() as tmp, ProcessPoolExecutor(args.workers) as ex:
        jobs = [(str(args.recordings), tmp, args.ambient, s, i) for s in seeds
                for i in range(CROSSINGS)]
        res = [c for c in ex.map(crossing, jobs, chunksize=2) if c is not None]
    own = [c for c in res if c[1]]
    n_false = sum(d > FALSE_REL for c in own for _, _, d in c[2])
    n_true = sum(d <= TRUE_REL for c in own for _, _, d in c[2])
    n_own = sum(c[3] for c in res)
    print(f"{len(res)} crossings, {n_own} read as own gait, {len(own)} with the gait's p-value "
          f"(own gait, or at a gait's level without a comb); their modes: {n_false} artefacts "
          f"(> {FALSE_REL:.0%} from every FE mode), {n_true} true")
    print("GAIT_FALSE_MODE_TABLE = (")
    for s, p in table(res):
        print(f"    ({s:.1f}, {p:.6f}),  # {round(p * (len(own) + 1))} of {len(own) + 1}")
    print(")")
    rest = [c for c in res if not c[1]]
    arts = [p for c in rest for _, p, d in c[2] if d > FALSE_REL]
    print(f"without the gait's p-value: {len(rest)} crossings, {len(arts)} artefacts, "
          f"{sum(p < 0.01 for p in arts)} of them with a white-noise p < 0.01")
    if not args.holdout:
        return
    from pedsense.signal.gait_noise import gait_p_value

    for k, name in enumerate(FILES):
        rows = table([c for c in res if c[0] != k])
        test = [c for c in own if c[0] == k]
        ps = [max(p, gait_p_value(s, rows)) for c in test for s, p, d in c[2] if d > FALSE_REL]
        rec_p = [min((max(p, gait_p_value(s, rows)) for s, p, d in c[2] if d > FALSE_REL),
                     default=1.0) for c in test]
        pt = [max(p, gait_p_value(s, rows)) for c in test for s, p, d in c[2] if d <= TRUE_REL]
        white = [p for c in test for _, p, d in c[2] if d > FALSE_REL]
        walk = Path(name).stem if Path(name).parent.name == "validation" else Path(name).parent.name
        print(f"held out {walk}: {len(test)} crossings, "
              f"{len(ps)} artefacts: p < 0.01 in {sum(p < 0.01 for p in ps)} "
              f"(white-noise p: {sum(p < 0.01 for p in white)}), p < 0.05 in "
              f"{sum(p < 0.05 for p in ps)} ({sum(p < 0.05 for p in white)}); records with an "
              f"artefact below 0.01 / 0.05: {sum(p < 0.01 for p in rec_p)} / "
              f"{sum(p < 0.05 for p in rec_p)} of {len(test)}; "
              f"true modes' p: {', '.join(f'{p:.3f}' for p in pt) or 'none'}")


if __name__ == "__main__":
    main()
