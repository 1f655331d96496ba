"""Parametric sweeps: a base scenario plus grids or random draws over dotted paths.

A sweep file is a scenario TOML (same layout as ``pedsense simulate``) with a
``[sweep]`` table::

    [sweep]
    grid = { "pedestrians.0.mass_kg" = [40, 60, 80], "bridge.damping_ratio" = [0, 0.01] }
    random = { "bridge.flexural_rigidity_Nm2" = { uniform = [5e8, 3e9] } }
    draws = 50          # random cases (each combined with every grid point)
    seed = 0            # of the random draws
    pedestrian = 0      # whose recording is identified
    vary_ambient_seed = false   # true: case i uses ambient.seed + i

Distributions: ``uniform = [lo, hi]``, ``loguniform = [lo, hi]``,
``normal = [mean, std]``, ``integers = [lo, hi]`` (inclusive), ``choice = [...]``.
Every case is validated before any is run; a bad file raises
:class:`~pedsense.errors.InputError` naming the key.
"""

from __future__ import annotations

import copy
import itertools
import math
import time
import tomllib
from collections.abc import Callable
from concurrent.futures import as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pedsense.errors import InputError
from pedsense.simulate import Scenario, simulate

SWEEP_KEYS = {"grid", "random", "draws", "seed", "pedestrian", "vary_ambient_seed"}
DISTRIBUTIONS = {"uniform", "loguniform", "normal", "integers", "choice"}
N_MODES = 3
MAX_CASES = 100_000
#: The example sweep that ships with the package (40 cases: the paper's standing case over
#: four body masses, two damping ratios and five random bridge stiffnesses);
#: ``pedsense sweep --example`` prints it.
EXAMPLE_SWEEP_PATH = Path(__file__).with_name("example_sweep.toml")


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the base scenario dict and one parameter dict per case."""

    base: dict[str, Any]
    cases: list[dict[str, Any]]
    pedestrian: int = 0
    vary_ambient_seed: bool = False
    source: str = "sweep"

    @property
    def parameters(self) -> list[str]:
        keys: list[str] = []
        for c in self.cases:
            for k in c:
                if k not in keys:
                    keys.append(k)
        return keys

    def scenario_dict(self, i: int) -> dict[str, Any]:
        d = copy.deepcopy(self.base)
        for path, value in self.cases[i].items():
            set_path(d, path, value, self.source)
        if self.vary_ambient_seed:
            amb = d.setdefault("ambient", {})
            amb["seed"] = int(amb.get("seed", 0)) + i
        return d


def set_path(d: dict[str, Any], path: str, value: Any, source: str = "sweep") -> None:
    """Set ``value`` at a dotted ``path`` (``pedestrians.0.mass_kg``) inside ``d``."""
    parts = path.split(".")
    if not path or any(p == "" for p in parts):
        raise InputError(f"{source}: sweep key {path!r} is not a dotted path")
    node: Any = d
    for j, part in enumerate(parts):
        last = j == len(parts) - 1
        where = ".".join(parts[: j + 1])
        if isinstance(node, list):
            if not part.isdigit():
                raise InputError(f"{source}: sweep key {path!r}: {where!r} needs a list index")
            k = int(part)
            if k >= len(node):
                raise InputError(f"{source}: sweep key {path!r}: index {k} out of range "
                                 f"({len(node)} entries)")
            if last:
                node[k] = value
            else:
                node = node[k]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            else:
                if part not in node:
                    node[part] = {}
                node = node[part]
        else:
            raise InputError(f"{source}: sweep key {path!r}: {'.'.join(parts[:j])!r} is not a table")


def _finite(x: float) -> bool:
    try:
        return math.isfinite(x)
    except OverflowError:  # an integer beyond any float
        return False


def _draw(rng: np.random.Generator, key: str, spec: Any, n: int, source: str) -> list[Any]:
    if not isinstance(spec, dict) or len(spec) != 1:
        raise InputError(f"{source}: sweep.random.{key!r} must be one of "
                         f"{{{', '.join(sorted(DISTRIBUTIONS))}}} = [...]")
    (kind, args), = spec.items()
    if kind not in DISTRIBUTIONS:
        raise InputError(f"{source}: sweep.random.{key!r}: unknown distribution {kind!r} "
                         f"(choose {', '.join(sorted(DISTRIBUTIONS))})")
    if not isinstance(args, list) or not args:
        raise InputError(f"{source}: sweep.random.{key!r}.{kind} needs a list")
    if kind == "choice":
        return [args[int(i)] for i in rng.integers(0, len(args), n)]
    where = f"{source}: sweep.random.{key!r}.{kind}"
    if len(args) != 2 or not all(isinstance(a, int | float) and not isinstance(a, bool) for a in args):
        raise InputError(f"{where} needs two numbers")
    if not all(_finite(a) for a in args):
        raise InputError(f"{where} needs finite numbers, got {args}")
    a, b = float(args[0]), float(args[1])
    if kind == "normal":
        if b < 0:
            raise InputError(f"{where}: std must be >= 0")
        return [float(x) for x in rng.normal(a, b, n)]
    if b < a:
        raise InputError(f"{where}: upper bound below lower bound")
    if kind == "uniform":
        if not math.isfinite(b - a):
            raise InputError(f"{where}: the range {args} is too wide to draw from")
        return [float(x) for x in rng.uniform(a, b, n)]
    if kind == "loguniform":
        if a <= 0:
            raise InputError(f"{where} needs positive bounds")
        return [float(x) for x in np.exp(rng.uniform(math.log(a), math.log(b), n))]
    lo, hi = args
    int64 = np.iinfo(np.int64)
    if not all(float(x).is_integer() for x in args):
        raise InputError(f"{where} needs whole-number bounds, got {args}")
    if not (int64.min <= lo and hi < int64.max):
        raise InputError(f"{where}: bounds {args} are beyond 64-bit integers")
    return [int(x) for x in rng.integers(int(lo), int(hi) + 1, n)]


def parse_sweep(data: dict[str, Any], source: str = "sweep") -> SweepSpec:
    """Validate a sweep (the TOML as a dict) and expand it into cases."""
    if "sweep" not in data or not isinstance(data["sweep"], dict):
        raise InputError(f"{source}: missing [sweep] table")
    sw = dict(data["sweep"])
    base = {k: copy.deepcopy(v) for k, v in data.items() if k != "sweep"}
    unknown = set(sw) - SWEEP_KEYS
    if unknown:
        raise InputError(f"{source}: sweep.{sorted(unknown)[0]}: unknown key "
                         f"(allowed: {', '.join(sorted(SWEEP_KEYS))})")
    grid = sw.get("grid", {})
    rand = sw.get("random", {})
    if not isinstance(grid, dict):
        raise InputError(f"{source}: sweep.grid must be a table of dotted paths")
    if not isinstance(rand, dict):
        raise InputError(f"{source}: sweep.random must be a table of dotted paths")
    if not grid and not rand:
        raise InputError(f"{source}: sweep needs a grid and/or random table")
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            raise InputError(f"{source}: sweep.grid.{k!r} must be a non-empty list")
    overlap = set(grid) & set(rand)
    if overlap:
        raise InputError(f"{source}: sweep key {sorted(overlap)[0]!r} is both in grid and random")
    draws = sw.get("draws")
    if rand:
        if not isinstance(draws, int) or isinstance(draws, bool) or draws < 1:
            raise InputError(f"{source}: sweep.draws must be a positive integer when sweep.random is given")
    elif draws is not None:
        raise InputError(f"{source}: sweep.draws given without sweep.random")
    seed = sw.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise InputError(f"{source}: sweep.seed must be a non-negative integer")
    ped = sw.get("pedestrian", 0)
    if not isinstance(ped, int) or isinstance(ped, bool) or ped < 0:
        raise InputError(f"{source}: sweep.pedestrian must be a non-negative integer")
    vary = sw.get("vary_ambient_seed", False)
    if not isinstance(vary, bool):
        raise InputError(f"{source}: sweep.vary_ambient_seed must be true or false")

    n_cases = math.prod(len(v) for v in grid.values()) * (draws if rand else 1)
    if n_cases > MAX_CASES:  # before expanding or drawing anything
        raise InputError(f"{source}: sweep expands to {n_cases} cases (limit {MAX_CASES})")
    grid_points = [dict(zip(grid, combo, strict=True)) for combo in itertools.product(*grid.values())]
    rng = np.random.default_rng(seed)
    drawn = {k: _draw(rng, k, spec, draws, source) for k, spec in rand.items()} if rand else {}
    rand_points = ([{k: drawn[k][i] for k in drawn} for i in range(draws)] if rand else [{}])
    cases = [{**g, **r} for r in rand_points for g in grid_points]
    spec = SweepSpec(base, cases, ped, vary, source)
    for i in range(len(cases)):  # validate every case before running any
        sc = Scenario.from_dict(spec.scenario_dict(i), source=f"{source} case {i}")
        if ped >= len(sc.pedestrians):
            raise InputError(f"{source}: sweep.pedestrian = {ped}, but case {i} has "
                             f"{len(sc.pedestrians)} pedestrian(s)")
    return spec


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep TOML file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark is no TOML statement
    except FileNotFoundError:
        raise InputError(f"{path}: no such sweep file") from None
    except (UnicodeDecodeError, IsADirectoryError):
        raise InputError(f"{path}: not a text (TOML) file") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: invalid TOML ({exc})") from None
    return parse_sweep(data, source=str(path))


def run_case(scenario_dict: dict[str, Any], pedestrian: int = 0) -> dict[str, Any]:
    """Simulate one case and identify it (blind, activity + speed/span hints); one result row."""
    from pedsense.studies.methods import blind_identify, match, paper_method

    tic = time.perf_counter()
    sc = Scenario.from_dict(scenario_dict)
    sim = simulate(sc)
    p = sc.pedestrians[pedestrian]
    hints: dict[str, Any] = {"activity": p.activity}
    speed = getattr(p, "resolved_speed_mps", None)
    if p.activity == "walking":
        hints.update(speed_mps=speed, span_m=sc.bridge.length_m)
    rec = sim.recording(pedestrian)
    idn = blind_identify(rec, **hints)
    true = list(sim.truth["bridge_frequencies_hz"][:N_MODES])
    coupled = sim.truth.get("coupled_frequencies_hz") or [math.nan] * N_MODES
    ref = [c if np.isfinite(c) else t for c, t in zip(coupled, true, strict=True)]
    found = match(idn.bridge_frequencies_hz, ref)
    pm = paper_method(rec, ref, walking_speed_mps=speed if p.activity == "walking" else None,
                      span_m=sc.bridge.length_m if p.activity == "walking" else None)
    row: dict[str, Any] = {}
    for n in range(N_MODES):
        row[f"true_f{n + 1}_hz"] = true[n]
        row[f"coupled_f{n + 1}_hz"] = coupled[n]
        row[f"identified_f{n + 1}_hz"] = math.nan if found[n] is None else found[n]
        row[f"paper_method_f{n + 1}_hz"] = math.nan if pm[n] is None else pm[n]
        row[f"error_f{n + 1}_pct"] = (math.nan if found[n] is None
                                      else 100.0 * (found[n] - ref[n]) / ref[n])
    row["pacing_hz"] = math.nan if idn.pacing_hz is None else float(idn.pacing_hz)
    row["n_bridge_frequencies"] = len(idn.bridge_frequencies_hz)
    row["bridge_frequencies_hz"] = " ".join(f"{f:.5f}" for f in idn.bridge_frequencies_hz)
    row["resolution_hz"] = float(idn.resolution_hz)
    row["wall_time_s"] = time.perf_counter() - tic
    return row


def run_sweep(spec: SweepSpec, workers: int = 1,
              progress: Callable[[], None] | None = None) -> Any:
    """Run every case (``workers`` processes) and return a pandas DataFrame, one row per case."""
    import pandas as pd

    n = len(spec.cases)
    rows: list[dict[str, Any] | None] = [None] * n
    from pedsense.studies.common import limit_blas_threads, process_pool

    limit_blas_threads(1)
    if workers <= 1 or n == 1:
        for i in range(n):
            rows[i] = run_case(spec.scenario_dict(i), spec.pedestrian)
            if progress:
                progress()
    else:
        with process_pool(min(workers, n)) as pool:
            futs = {pool.submit(run_case, spec.scenario_dict(i), spec.pedestrian): i for i in range(n)}
            for fut in as_completed(futs):
                rows[futs[fut]] = fut.result()
                if progress:
                    progress()
    params = spec.parameters
    table = []
    for i, row in enumerate(rows):
        assert row is not None
        rec: dict[str, Any] = {"case": i}
        rec.update({k: spec.cases[i].get(k) for k in params})
        if spec.vary_ambient_seed:
            rec["ambient.seed"] = spec.scenario_dict(i).get("ambient", {}).get("seed")
        rec.update(row)
        table.append(rec)
    return pd.DataFrame(table)


def write_table(df: Any, path: str | Path) -> Path:
    """Write the results as CSV or Parquet (by extension), atomically."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".parquet"):
        raise InputError(f"{path}: results must be .csv or .parquet")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        if suffix == ".csv":
            df.to_csv(tmp, index=False)
        else:
            try:
                df.to_parquet(tmp, index=False)
            except ImportError as exc:
                raise InputError("writing Parquet needs pyarrow; use a .csv path") from exc
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
