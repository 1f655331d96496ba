"""How often a crowd record's f_b1 lies within +-1 u / +-1.96 u of its coupled f_b1.

The records are those of the crowd metric (``pedsense validate --crowd``): trial ``t`` of seed
``s`` is :func:`pedsense.crowd.validate.draw_trial`, each of its crossings simulated on its own
and identified blind with the crowd's options (``crowd_identify_options``), as the metric does.
A record's *f_b1 mode* is its identified mode nearest the frequency its noise-free record holds
(:func:`pedsense.crowd.validate.coupled_f1_hz`: the coupled f_b1, the pedestrian's added mass
included; a walker's crossing mean), where one lies within 3 % of it (``FOUND_WINDOW_REL``, the
oracle's window); records without one are left out. The share of f_b1 modes within +-1 u and
+-1.96 u of the coupled value (u: the mode's ``uncertainty_hz``) is printed per activity, then by
the bridge's damping ratio (docs/identification.md, "How honest is the uncertainty"), and within
+-1.96 u of the *empty* bridge's FE f_b1.

Each trial's blind consensus (one-sided, walkers preferred, as ``run_trial``) is voted from the
same identifications and, with ``--check DIR``, compared with the saved crowd-metric run
``DIR/c<N>_s<seed>.json`` (``pedsense validate --crowd --json``): it should be the same.

    python scripts/crowd_coverage.py --save /tmp/cov.json       # 14 000 records, ~20 min
    python scripts/crowd_coverage.py --load /tmp/cov.json       # print the tables again
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

SEEDS = "0,4242,31337,777,99,2027,5150"
DAMPING_EDGES = (0.005, 0.012)  # the table's columns: xi < 0.5 %, 0.5-1.2 %, >= 1.2 %
ACTIVITIES = ("standing", "jumping", "walking")


def trial_rows(args: tuple[int, int, int]) -> dict:
    """Simulate and identify trial ``trial`` of ``seed``: one row per record, and the consensus."""
    from pedsense.crowd.aggregate import consensus_from_identifications, crowd_identify_options
    from pedsense.crowd.validate import FOUND_WINDOW_REL, coupled_f1_hz, draw_trial
    from pedsense.signal import identify
    from pedsense.simulate import Scenario, simulate

    seed, trial, crossings = args
    bridge, scenarios = draw_trial(seed, trial, crossings)
    opts = crowd_identify_options(None)
    rows, idents = [], []
    fe1 = None
    for d in scenarios:
        sim = simulate(Scenario.from_dict(d))
        ident = identify(sim.recording(0), use_metadata=False, **opts)
        idents.append(ident)
        fe1 = float(sim.truth["bridge_frequencies_hz"][0])
        fc = coupled_f1_hz(sim)
        near = [m for m in ident.modes if abs(m.frequency_hz / fc - 1.0) <= FOUND_WINDOW_REL]
        m = min(near, key=lambda m: abs(m.frequency_hz - fc)) if near else None
        rows.append({
            "activity": d["pedestrians"][0]["activity"], "coupled_f1_hz": fc,
            "f_hz": None if m is None else float(m.frequency_hz),
            "u_hz": None if m is None else float(m.uncertainty_hz),
            "source": None if m is None else m.source,
        })
    cons = consensus_from_identifications(idents, estimator="one-sided", prefer_walkers=True)
    return {"seed": seed, "trial": trial, "damping_ratio": float(bridge["damping_ratio"]),
            "fe_f1_hz": fe1, "consensus_hz": [float(f) for f in cons.frequencies_hz],
            "records": rows}


def _cell(z: np.ndarray) -> str:
    if z.size == 0:
        return "-"
    return f"{100 * np.mean(np.abs(z) <= 1.0):.0f} / {100 * np.mean(np.abs(z) <= 1.96):.0f} % ({z.size})"


def report(trials: list[dict]) -> None:
    """Print the coverage tables of docs/identification.md from the trials' rows."""
    rows = [(r["activity"], t["damping_ratio"], (r["f_hz"] - r["coupled_f1_hz"]) / r["u_hz"],
             (r["f_hz"] - t["fe_f1_hz"]) / r["u_hz"])
            for t in trials for r in t["records"] if r["f_hz"] is not None]
    n_rec = sum(len(t["records"]) for t in trials)
    print(f"{len(trials)} trials, {n_rec} records, {len(rows)} with an f_b1 mode within 3 % "
          "of the coupled f_b1")
    print("activity: within +-1 u / +-1.96 u of the coupled f_b1 (records); "
          "within +-1.96 u of the empty bridge's FE f_b1")
    for a in ACTIVITIES:
        z = np.array([r[2] for r in rows if r[0] == a])
        ze = np.array([r[3] for r in rows if r[0] == a])
        print(f"  {a:9s} {_cell(z)}; empty {100 * np.mean(np.abs(ze) <= 1.96):.0f} %")
    lo, hi = DAMPING_EDGES
    print(f"by bridge damping: xi < {100 * lo:g} % | {100 * lo:g}-{100 * hi:g} % | >= {100 * hi:g} %")
    for a in ACTIVITIES:
        cells = []
        for keep in (lambda x: x < lo, lambda x: lo <= x < hi, lambda x: x >= hi):
            cells.append(_cell(np.array([r[2] for r in rows if r[0] == a and keep(r[1])])))
        print(f"  {a:9s} " + " | ".join(cells))


def check(trials: list[dict], directory: Path, crossings: int) -> None:
    """Compare each trial's consensus with a saved crowd-metric run's (same seeds, trials)."""
    same = differ = 0
    for t in trials:
        f = directory / f"c{crossings}_s{t['seed']}.json"
        if not f.exists():
            continue
        saved = {r["trial"]: r["consensus_hz"] for r in json.loads(f.read_text())["results"]}
        if t["trial"] not in saved:
            continue
        if np.allclose(saved[t["trial"]], t["consensus_hz"], rtol=1e-9, atol=0.0) and len(
                saved[t["trial"]]) == len(t["consensus_hz"]):
            same += 1
        else:
            differ += 1
    print(f"consensus against the saved runs in {directory}: {same} trials identical, "
          f"{differ} differ")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default=SEEDS)
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--crossings", type=int, default=20)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--save", type=Path, help="write the trials' rows here (JSON)")
    ap.add_argument("--load", type=Path, help="print the tables of a --save file, no run")
    ap.add_argument("--check", type=Path,
                    help="a directory of saved crowd runs c<N>_s<seed>.json to compare with")
    args = ap.parse_args()
    if args.load:
        trials = json.loads(args.load.read_text())["trials"]
    else:
        jobs = [(int(s), t, args.crossings) for s in args.seeds.split(",")
                for t in range(args.trials)]
        t0 = time.perf_counter()
        if args.workers == 1:
            trials = []
            for i, j in enumerate(jobs):
                trials.append(trial_rows(j))
                if (i + 1) % 50 == 0:
                    print(f"{i + 1} / {len(jobs)} trials, {time.perf_counter() - t0:.0f} s",
                          flush=True)
        else:
            with ProcessPoolExecutor(args.workers) as ex:
                trials = list(ex.map(trial_rows, jobs))
        if args.save:
            args.save.write_text(json.dumps({"crossings": args.crossings, "trials": trials}))
    report(trials)
    if args.check:
        check(trials, args.check, args.crossings)


if __name__ == "__main__":
    main()
