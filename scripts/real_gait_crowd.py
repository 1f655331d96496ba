"""Crowds of real walks over a simulated bridge: what the consensus reports.

Each crossing is a real rigid-ground walk from the Oxford step-counter DataSet
(``../shared/recordings/oxford-step-counter``; Oxford-step-counter/DataSet on GitHub,
CC BY 4.0), time-warped to a cadence of its own (0.88-1.30x) and started at a random
offset, plus a simulated crossing of the paper's bridge by a walker at that cadence
(:func:`pedsense.studies.gait_baseline.simulate_with_baseline`), identified as a crowd
record. Crowds of N such crossings are voted (:func:`pedsense.crowd.consensus`); the script
prints, per N, how many consensus modes lie within 0.5 % of f_b1, f_b2, f_b3 and how many
lie more than 3 % from every FE mode (docs/crowdsensing.md, §1 step 2 and its design record).

    python scripts/real_gait_crowd.py [--recordings DIR] [--seeds 0,1,2,3,4] [--ambient 1.0]
                                      [--alpha-modes none|ALPHA]
"""

from __future__ import annotations

import argparse
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

FILES = ("validation/user1_hand_1506421989895.csv",
         "validation/user2_frontpocket_1506422217391.csv",
         "optimisation/Samsung_Carmelo_Hard_FrontPocket_1/accelerometer.csv",
         "optimisation/Pixel_Jamie_Hard_InHand_1/accelerometer.csv")
BRIDGE = {"length_m": 33.0, "flexural_rigidity_Nm2": 1.389e9, "mass_per_length_kgm": 224.0,
          "elements": 10, "damping_ratio": 0.005}
CROSSINGS = 40


def crossing_record(args):
    """One crossing's record: ``(walk index, Recording)``, or None where the simulation refused
    the cadence. ``args``: ``(recordings folder, scratch folder, ambient N, seed, index)``."""
    root, tmp, ambient, seed, i = args
    from pedsense.errors import InputError
    from pedsense.recordings.io import read_recording
    from pedsense.recordings.pedsense_csv import write_pedsense_csv
    from pedsense.simulate import Scenario
    from pedsense.studies.gait_baseline import simulate_with_baseline

    rng = np.random.default_rng([seed, i, 7])
    k = int(rng.integers(len(FILES)))
    warp = round(float(rng.uniform(0.88, 1.30)), 4)
    path = Path(tmp) / f"warp_{seed}_{i}.csv"
    seg = read_recording(Path(root) / FILES[k]).longest_segment()
    # time-warped: cadence x warp, accelerations x warp^2 (the same motion, faster)
    write_pedsense_csv(path, (seg.time_s - seg.time_s[0]) / warp, [seg.acceleration_mps2 * warp**2])
    duration = seg.duration_s / warp
    scen = Scenario.from_dict({
        "bridge": BRIDGE, "ambient": {"force_std_N": ambient, "seed": int(rng.integers(1e9))},
        "simulation": {"sample_rate_hz": 100.0},
        "pedestrians": [{"activity": "walking", "mass_kg": float(rng.uniform(45, 100)),
                         "gait": "normal"}]})
    try:
        _, recs, _ = simulate_with_baseline(scen, path, offset_s=float(rng.uniform(2, duration - 30)))
    except InputError:
        return None
    return k, recs[0]


def _crossing(args):
    """One crossing's identification as a crowd record (or None where the simulation refused
    the cadence)."""
    from pedsense.crowd.aggregate import crowd_identify_options
    from pedsense.signal import identify

    made = crossing_record(args)
    return None if made is None else identify(made[1], **crowd_identify_options(None))


def main() -> None:
    from pedsense.crowd.aggregate import consensus_from_identifications
    from pedsense.model import Footbridge

    here = Path(__file__).resolve().parents[2] / "shared" / "recordings" / "oxford-step-counter"
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recordings", type=Path, default=here)
    ap.add_argument("--seeds", default="0,1,2,3,4")
    ap.add_argument("--ambient", type=float, default=1.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--alpha-modes", default=None,
                    help="coincidence_alpha_modes of the vote ('none': off, as before 2026-12-15; "
                         "default: the consensus default)")
    args = ap.parse_args()
    vote = {} if args.alpha_modes is None else {
        "coincidence_alpha_modes": None if args.alpha_modes == "none" else float(args.alpha_modes)}
    seeds = [int(s) for s in args.seeds.split(",")]
    fe = Footbridge(**BRIDGE).frequencies_hz[:6]
    with tempfile.TemporaryDirectory() as tmp, ProcessPoolExecutor(args.workers) as ex:
        jobs = [(str(args.recordings), tmp, args.ambient, s, i) for s in seeds for i in range(CROSSINGS)]
        ids = list(ex.map(_crossing, jobs, chunksize=2))
    for n in (5, 10, 20, 40):
        found = [0, 0, 0]
        false = trials = 0
        for j, _ in enumerate(seeds):
            block = [x for x in ids[j * CROSSINGS:(j + 1) * CROSSINGS] if x is not None]
            for a in range(0, len(block) - n + 1, n):
                trials += 1
                c = consensus_from_identifications(block[a:a + n], ["walking"] * n, **vote)
                for m in c.modes:
                    d = np.abs(m.frequency_hz / fe - 1)
                    if d[:3].min() < 0.005:
                        found[int(np.argmin(d[:3]))] += 1
                    elif d.min() > 0.03:
                        false += 1
        print(f"N = {n}: {trials} crowds; f_b1 / f_b2 / f_b3 within 0.5 %: "
              f"{found[0]} / {found[1]} / {found[2]}; modes > 3 % from every FE mode: {false}")


if __name__ == "__main__":
    main()
