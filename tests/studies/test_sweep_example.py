"""``pedsense sweep --example``: the shipped example sweep, printed, runs as a sweep file."""

from clihelpers import one_line_error
from pedsense.studies.sweep import EXAMPLE_SWEEP_PATH, load_sweep


def test_example_is_printed_whole_and_loads_as_40_cases(run_cli, tmp_path):
    r = run_cli("sweep", "--example")
    assert r.code == 0, r.err
    assert r.out == EXAMPLE_SWEEP_PATH.read_text(encoding="utf-8")
    mine = tmp_path / "my_sweep.toml"
    mine.write_text(r.out, encoding="utf-8")
    spec = load_sweep(mine)
    assert len(spec.cases) == 40  # 4 masses x 2 damping ratios x 5 draws
    assert set(spec.parameters) >= {"pedestrians.0.mass_kg", "bridge.damping_ratio",
                                    "bridge.flexural_rigidity_Nm2"}


def test_example_takes_no_file_and_a_file_is_needed_without_it(run_cli, tmp_path):
    one_line_error(run_cli("sweep", "--example", str(tmp_path / "x.toml")),
                   "--example prints the example sweep file and takes no SWEEP_FILE")
    one_line_error(run_cli("sweep"), "give a SWEEP_FILE", "--example")
    assert list(tmp_path.iterdir()) == []
