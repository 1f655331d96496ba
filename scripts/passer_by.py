"""A standing record with someone walking past: how often f_b1 is within 1 % of the coupled value.

The records are ``pedsense validate``'s standing cases (:func:`pedsense.signal.validate.draw_case`,
cases 0, 3, 6, ... of a seed) with a walker added: normal gait, 70 kg, stepping on 1 s after
the record starts (the standing person's recording is recording 0). Each is identified told
``standing`` (``use_metadata=False, activity="standing"``), so the walker's gait comb is a
foreign one whose lines the mode fit leaves out (docs/identification.md, step 9, "A fixed
sensor's comb is different"). f_b1 is the lowest reported mode, scored against the coupled f_b1
of the bridge with the standing person on it (the simulator's truth; walkers are left out of it).
Without ``--passer-by`` the same cases are scored alone, as ``validate`` does.

    python scripts/passer_by.py                   # seeds 5 (80 records) and 6 (100), minutes
    python scripts/passer_by.py --seeds 5 --records 40 --blind
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor

WALKER = {"activity": "walking", "gait": "normal", "mass_kg": 70.0, "start_time_s": 1.0}
TOLERANCE_REL = 0.01


def one(args: tuple[int, int, bool, bool]) -> tuple[bool, bool | None]:
    """(told standing: within 1 %, blind: within 1 % or None when not asked) for one case."""
    from pedsense.signal.identify import identify
    from pedsense.signal.validate import draw_case
    from pedsense.simulate import Scenario, simulate

    seed, case, passer_by, blind = args
    d = draw_case(seed, case)
    assert d["pedestrians"][0]["activity"] == "standing"
    if passer_by:
        d["pedestrians"].append(dict(WALKER))
    sim = simulate(Scenario.from_dict(d))
    rec = sim.recording(0)
    fc = sim.truth["coupled_frequencies_hz"][0]

    def hit(ident) -> bool:
        f = ident.bridge_frequencies_hz
        return bool(f) and abs(f[0] / fc - 1.0) <= TOLERANCE_REL

    told = hit(identify(rec, use_metadata=False, activity="standing"))
    return told, hit(identify(rec, use_metadata=False)) if blind else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="5,6")
    ap.add_argument("--records", default="80,100", help="standing records per seed")
    ap.add_argument("--alone", action="store_true", help="leave the walker out")
    ap.add_argument("--blind", action="store_true", help="also identify blind")
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    counts = [int(n) for n in args.records.split(",")]
    if len(counts) == 1:
        counts *= len(seeds)
    with ProcessPoolExecutor(args.workers) as ex:
        for seed, n in zip(seeds, counts, strict=True):
            jobs = [(seed, 3 * i, not args.alone, args.blind) for i in range(n)]
            out = list(ex.map(one, jobs))
            told = sum(t for t, _ in out)
            line = (f"seed {seed}: {n} standing records{'' if args.alone else ' with a passer-by'}"
                    f", f_b1 within 1 % of the coupled value told 'standing' in {told} "
                    f"({100 * told / n:.1f} %)")
            if args.blind:
                b = sum(bool(x) for _, x in out)
                line += f", blind in {b} ({100 * b / n:.1f} %)"
            print(line, flush=True)


if __name__ == "__main__":
    main()
