"""A standing (or jumping) record between two real walks: does ``identify --activity standing``
(``jumping``) find f_b1?

Each record is one standing case of ``pedsense validate``'s draw (cases 0, 3, ..., 297 of each
seed: a random bridge, person, position, damping and noise; with ``--activity jumping`` its
jumping cases 1, 4, ..., 298) put between 8-15 s and 5-12 s of
a real rigid-ground walk from the Oxford step-counter DataSet
(``../shared/recordings/oxford-step-counter``; Oxford-step-counter/DataSet on GitHub,
CC BY 4.0), the phone walking onto the span and off it. The script prints, for the records
with the walks and for the standing records alone, how many give f_b1 within 1 % of the
coupled frequency and how many report a mode more than 3 % from every FE mode
(docs/identification.md, step 1 and its design record).

    python scripts/standing_between_walks.py [--recordings DIR] [--seeds 1,11] [--workers 2]
        [--activity standing|jumping]
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

FILES = ("validation/user1_hand_1506421989895.csv",
         "validation/user2_frontpocket_1506422217391.csv",
         "optimisation/Samsung_Carmelo_Hard_FrontPocket_1/accelerometer.csv",
         "optimisation/Pixel_Jamie_Hard_InHand_1/accelerometer.csv")


def _case(args):
    """(coupled f_b1, {"with walks" | "alone": (lowest mode or None, any mode > 3 % off)})."""
    root, seed, case, activity = args
    from pedsense.recordings.io import read_recording
    from pedsense.recordings.recording import Recording
    from pedsense.signal import identify
    from pedsense.signal.validate import draw_case
    from pedsense.simulate import Scenario, simulate

    sim = simulate(Scenario.from_dict(draw_case(seed, case)))
    standing = sim.recording(0)  # or jumping
    f1 = float(sim.truth["coupled_frequencies_hz"][0])
    fe = np.asarray(sim.truth["bridge_frequencies_hz"], float)
    rng = np.random.default_rng([seed, case, 7])
    walk = read_recording(Path(root) / FILES[(case // 3) % len(FILES)])
    fs = standing.sample_rate_hz
    # the walk on the simulation's clock (the Pixel and the pocket Samsung record faster)
    t = np.arange(0.0, walk.duration_s - 0.1, 1.0 / fs)
    w = np.interp(t, walk.time_s - walk.time_s[0], walk.acceleration_mps2)
    i0, i1 = int(rng.uniform(10, 60) * fs), int(rng.uniform(70, 140) * fs)
    on, off = int(rng.uniform(8, 15) * fs), int(rng.uniform(5, 12) * fs)
    a = np.concatenate([w[i0:i0 + on], standing.acceleration_mps2, w[i1:i1 + off]])
    mixed = Recording(np.arange(a.size) / fs, a, fs, provenance={"source": "walk-stand-walk"})
    out = {}
    for tag, rec in (("with walks", mixed), ("alone", standing)):
        bf = identify(rec, activity=activity, use_metadata=False).bridge_frequencies_hz
        false = any(np.min(np.abs(fe / f - 1.0)) > 0.03 for f in bf)
        out[tag] = (bf[0] if bf else None, false)
    return f1, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recordings", default=str(Path(__file__).resolve().parents[2] / "shared"
                                                / "recordings" / "oxford-step-counter"))
    ap.add_argument("--seeds", default="1,11")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--activity", choices=("standing", "jumping"), default="standing")
    args = ap.parse_args()
    first = 0 if args.activity == "standing" else 1  # validate's draw cycles the activities
    jobs = [(args.recordings, int(s), c, args.activity)
            for s in args.seeds.split(",") for c in range(first, 300, 3)]
    with ProcessPoolExecutor(args.workers) as pool:
        res = list(pool.map(_case, jobs, chunksize=2))
    for tag in ("with walks", "alone"):
        ok = sum(1 for f1, o in res if o[tag][0] is not None and abs(o[tag][0] / f1 - 1) <= 0.01)
        false = sum(1 for _, o in res if o[tag][1])
        print(f"{tag}: {len(res)} {args.activity} records, f_b1 within 1 % of the coupled value in "
              f"{ok} ({100 * ok / len(res):.1f} %), a mode > 3 % from every FE mode in {false}")


if __name__ == "__main__":
    main()
