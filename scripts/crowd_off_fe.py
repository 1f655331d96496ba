"""Consensus modes more than 3 % from every FE mode, in saved crowd-metric runs.

Reads the JSON of ``pedsense validate --crowd N --trials 100 --seed S --json`` runs (one file
per crowd size and seed, ``--pattern``), rebuilds each trial's bridge from the crowd metric's
draw (:func:`pedsense.crowd.validate.draw_trial`, the same ``[seed, trial]`` generator) and
takes its FE frequencies (:class:`pedsense.model.Footbridge`, every mode of its 10 elements).
Every consensus mode counts; it is *off* when it lies more than 3 % from every FE mode, as
counted since 2026-12-15 (docs/crowdsensing.md, "What it gives"; the code of c30b5da gives its
55 of 1 293 at N = 5 as 55 of 1 295). The modes below the FE f_b3 are also counted apart.

    python scripts/crowd_off_fe.py DIR                       # files DIR/c20_s0.json, ...
    python scripts/crowd_off_fe.py DIR --pattern 'b_{n}_{seed}.json'
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

SEEDS = "0,4242,31337,777,99,2027,5150"
OFF_REL = 0.03


def count(path: Path, seed: int, crossings: int) -> tuple[int, int, int, int]:
    """(modes below f_b3, of them off every FE mode, modes at or above f_b3, of them off)."""
    from pedsense.crowd.validate import draw_trial
    from pedsense.model import Footbridge

    run = json.loads(path.read_text())
    if run.get("crossings", crossings) != crossings or run.get("seed", seed) != seed:
        raise SystemExit(f"{path}: a run of N = {run.get('crossings')}, seed {run.get('seed')}")
    below = off_below = above = off_above = 0
    for r in run["results"]:
        bridge, _ = draw_trial(seed, int(r["trial"]), crossings)
        fe = np.asarray(Footbridge(**bridge).frequencies_hz)
        if abs(fe[0] / r["f1_hz"] - 1.0) > 1e-9 or abs(fe[1] / r["f2_hz"] - 1.0) > 1e-9:
            raise SystemExit(f"{path}: trial {r['trial']}'s FE modes are not the run's "
                             f"({fe[0]:.4f} / {r['f1_hz']:.4f} Hz)")
        for f in r["consensus_hz"]:
            off = bool(np.min(np.abs(f / fe - 1.0)) > OFF_REL)
            if f < fe[2]:
                below += 1
                off_below += off
            else:
                above += 1
                off_above += off
    return below, off_below, above, off_above


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("directory", type=Path)
    ap.add_argument("--pattern", default="c{n}_s{seed}.json",
                    help="file name of a run, with {n} (crowd size) and {seed}")
    ap.add_argument("--seeds", default=SEEDS)
    ap.add_argument("--sizes", default="20,5")
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    for n in (int(x) for x in args.sizes.split(",")):
        tot = np.zeros(4, dtype=int)
        per_seed = []
        for s in seeds:
            c = np.array(count(args.directory / args.pattern.format(n=n, seed=s), s, n))
            tot += c
            per_seed.append(f"{s}: {c[1] + c[3]} of {c[0] + c[2]}")
        print(f"N = {n}: {tot[1] + tot[3]} of {tot[0] + tot[2]} consensus modes lie more than "
              f"{100 * OFF_REL:g} % from every FE mode ({'; '.join(per_seed)}); of those below "
              f"f_b3, {tot[1]} of {tot[0]}")


if __name__ == "__main__":
    main()
