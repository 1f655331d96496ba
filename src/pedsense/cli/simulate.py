"""``pedsense simulate`` and ``pedsense modes``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import app, fail, flags_in_errors
from pedsense.cli._files import StagedWrite, check_output_file, write_staged
from pedsense.errors import InputError


def _check_outputs(out: Path | None, details: Path | None) -> None:
    """One-line error, before any work, for output paths that are folders or coincide."""
    from pedsense.recordings.pedsense_csv import sidecar_path

    targets: list[tuple[str, Path]] = []
    if out is not None:
        targets += [("--out", out), ("the --out sidecar", sidecar_path(out))]
    if details is not None:
        targets.append(("--details", details))
    seen: dict[Path, str] = {}
    for what, path in targets:
        check_output_file(what, path)
        key = path.resolve()
        if key in seen:
            hint = " (the sidecar is --out with a .json suffix)" if "sidecar" in seen[key] + what else ""
            raise InputError(f"{seen[key]} and {what} {path} are the same file; choose distinct "
                             f"output paths{hint}")
        seen[key] = f"{what} {path}"


@app.command("simulate")
def simulate_cmd(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML file (see docs/simulation.md).")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="CSV to write (+ a .json sidecar beside it); with --format phyphox and several "
                                   "pedestrians, <stem>_pedestrian_<i>.csv instead. Folders "
                                   "missing on the path are created.")
    ] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print the sidecar JSON to stdout.")] = False,
    fmt: Annotated[
        str,
        typer.Option(
            "--format",
            help="'pedsense' (one CSV, a column per pedestrian) or 'phyphox' "
            "(one phyphox 'Acceleration with g' CSV per pedestrian).",
        ),
    ] = "pedsense",
    tilt_deg: Annotated[
        float, typer.Option(help="Phone tilt about its x axis for --format phyphox (degrees).")
    ] = 0.0,
    gait_baseline: Annotated[
        Path | None,
        typer.Option(
            "--gait-baseline",
            help="A real rigid-ground walking recording: its vertical acceleration is added to "
            "each walker's simulated bridge-induced response (and its pacing rate is used).",
        ),
    ] = None,
    baseline_offset_s: Annotated[
        float, typer.Option(help="Where in the baseline recording to start (s).")
    ] = 0.0,
    details: Annotated[
        Path | None,
        typer.Option(
            "--details",
            help="Also write a CSV of positions, contact forces (N, downward) and the bridge "
            "response at simulation.stations_m.",
        ),
    ] = None,
) -> None:
    """Simulate pedestrian-footbridge interaction and write what each phone records."""
    from pedsense.recordings.writers import export_simulation, write_details_csv
    from pedsense.simulate import Scenario, simulate
    from pedsense.studies.gait_baseline import simulate_with_baseline

    if out is None and not json_out and details is None:
        raise fail("give --out FILE.csv, --details FILE.csv and/or --json")
    if fmt not in ("pedsense", "phyphox"):
        raise fail(f"--format must be 'pedsense' or 'phyphox', got {fmt!r}")
    if not math.isfinite(tilt_deg):
        raise fail(f"--tilt-deg must be a finite angle in degrees, got {tilt_deg}")
    if not math.isfinite(baseline_offset_s):
        raise fail(f"--baseline-offset-s must be a finite time in seconds, got {baseline_offset_s}")
    # options that would otherwise be silently ignored
    if tilt_deg != 0.0 and fmt != "phyphox":
        raise fail("--tilt-deg applies to --format phyphox (a pedsense CSV holds the vertical)")
    if baseline_offset_s != 0.0 and gait_baseline is None:
        raise fail("--baseline-offset-s applies to --gait-baseline: give the baseline recording")
    _check_outputs(out, details)
    sc = Scenario.from_toml(scenario)
    if out is not None and not sc.pedestrians:
        raise fail(f"{scenario}: no [[pedestrians]], so no phone recording for --out; add a "
                   "pedestrian, or use --details (with simulation.stations_m) or --json for the "
                   "bridge alone")
    if details is not None and not sc.pedestrians and not sc.simulation.stations_m:
        raise fail(f"{scenario}: nothing for --details: no [[pedestrians]] and no "
                   "simulation.stations_m")
    if gait_baseline is not None and not any(p.activity == "walking" for p in sc.pedestrians):
        raise fail(f"{scenario}: --gait-baseline applies to walking pedestrians; the scenario "
                   "has none")
    if gait_baseline is not None:
        from pedsense.recordings.generic_csv import BY_HEADER

        # the baseline is read as it is (no option picks its column): a reader's advice to
        # choose with column= is said as the header names it reads without one
        with flags_in_errors(BY_HEADER):
            sim, recordings, extra = simulate_with_baseline(sc, gait_baseline, baseline_offset_s)
    else:
        sim = simulate(sc)
        recordings = [sim.recording(i) for i in range(len(sc.pedestrians))]
        extra = {}
    sidecar = sim.sidecar()
    sidecar.update(extra)
    jobs: list[StagedWrite] = []
    if out is not None:
        jobs.append(("--out", out.parent, lambda stage: export_simulation(
            stage / out.name, recordings, sidecar, fmt=fmt, tilt_deg=tilt_deg)))
    if details is not None:
        def write_details(stage: Path) -> list[Path]:
            write_details_csv(stage / details.name, sim.time_s, sim.detail_columns())
            return [stage / details.name]

        jobs.append(("--details", details.parent, write_details))
    written = write_staged(jobs)
    if not json_out:
        for p in written:
            typer.echo(f"wrote {p}")
    if json_out:
        typer.echo(json.dumps(sidecar, indent=2))


@app.command("modes")
def modes_cmd(
    length: Annotated[float, typer.Option("--length", help="Span L (m).")] = 33.0,
    ei: Annotated[float, typer.Option("--ei", help="Flexural rigidity EI (N m^2).")] = 1.389e9,
    mass: Annotated[float, typer.Option("--mass", help="Mass per unit length (kg/m).")] = 224.0,
    elements: Annotated[int, typer.Option("--elements", help="Number of beam elements (2-400).")] = 10,
    count: Annotated[int, typer.Option("--count", help="How many modes to print: 1 to 2 per element (a simply supported beam of N elements has 2N free degrees of freedom, so 2N modes).")] = 5,
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Natural frequencies of a simply supported footbridge (FE and closed form)."""
    from pedsense.errors import InputError
    from pedsense.model import Footbridge
    from pedsense.model.bridge import MAX_ELEMENTS, PARAMETER_RANGES

    # the model's own checks name the scenario keys (bridge.length_m): here the options
    for opt, key, value in (("--length", "length_m", length), ("--ei", "flexural_rigidity_Nm2", ei),
                            ("--mass", "mass_per_length_kgm", mass)):
        lo, hi, unit = PARAMETER_RANGES[key]
        if not lo <= value <= hi:  # also NaN
            raise fail(f"{opt} must be between {lo:g} and {hi:g} {unit}, got {value:g}")
    if not 2 <= elements <= MAX_ELEMENTS:
        raise fail(f"--elements must be from 2 to {MAX_ELEMENTS}, got {elements}")
    if count < 1:
        raise fail(f"--count must be at least 1, got {count}")
    try:
        bridge = Footbridge(length, ei, mass, elements)
    except InputError as exc:  # the first natural frequency out of range
        raise fail(str(exc).replace("bridge: ", "--length, --ei and --mass: ", 1)) from None
    n_modes = int(bridge.frequencies_hz.size)
    if count > n_modes:
        more = (f"give --elements {math.ceil(count / 2)} or more" if count <= 2 * MAX_ELEMENTS
                else f"at most {2 * MAX_ELEMENTS} with --elements {MAX_ELEMENTS}")
        raise fail(f"--count {count}: a beam of {elements} elements has {n_modes} modes (2 per "
                   f"element); {more}")
    n = count
    fe = [float(f) for f in bridge.frequencies_hz[:n]]
    exact = [float(f) for f in bridge.analytic_frequencies_hz(n)]
    if json_out:
        typer.echo(json.dumps({"frequencies_hz": fe, "analytic_frequencies_hz": exact,
                               "elements": elements}))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"Footbridge L={length:g} m, EI={ei:.4g} N m², m={mass:g} kg/m, {elements} elements")
    table.add_column("mode", justify="right")
    table.add_column("FE (Hz)", justify="right")
    table.add_column("closed form (Hz)", justify="right")
    for i, (a, b) in enumerate(zip(fe, exact, strict=True), start=1):
        table.add_row(str(i), f"{a:.4f}", f"{b:.4f}")
    Console().print(table)
