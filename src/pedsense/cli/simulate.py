"""``pedsense simulate`` and ``pedsense modes``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from pedsense.cli import app, fail


@app.command("simulate")
def simulate_cmd(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML file (see docs/simulation.md).")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="CSV to write (+ a .json sidecar beside it).")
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
    sc = Scenario.from_toml(scenario)
    if gait_baseline is not None:
        sim, recordings, extra = simulate_with_baseline(sc, gait_baseline, baseline_offset_s)
    else:
        sim = simulate(sc)
        recordings = [sim.recording(i) for i in range(len(sc.pedestrians))]
        extra = {}
    sidecar = sim.sidecar()
    sidecar.update(extra)
    written = []
    if out is not None:
        written += export_simulation(out, recordings, sidecar, fmt=fmt, tilt_deg=tilt_deg)
    if details is not None:
        write_details_csv(details, sim.time_s, sim.detail_columns())
        written.append(details)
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
    elements: Annotated[int, typer.Option("--elements", help="Number of beam elements.")] = 10,
    count: Annotated[int, typer.Option("--count", help="How many modes to print.")] = 5,
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Natural frequencies of a simply supported footbridge (FE and closed form)."""
    from pedsense.model import Footbridge

    bridge = Footbridge(length, ei, mass, elements)
    n = max(1, min(count, bridge.frequencies_hz.size))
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
