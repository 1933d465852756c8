"""Parameter sweeps: the grid of combinations, skipped unreachable ones, rows equal to direct solves."""

import numpy as np
import pytest

import pedaling
from pedaling.cli import main
from pedaling.errors import ConfigError
from pedaling.metrics import cycle_mean, moment_cost
from pedaling.sweep import SUMMARY_COLUMNS, parse_vary, sweep


def test_parse_vary_range_and_list():
    key, values = parse_vary("bike.hip_height=0.60:0.70:21")
    assert key == "bike.hip_height" and len(values) == 21
    np.testing.assert_allclose([values[0], values[10], values[20]], [0.60, 0.65, 0.70], atol=1e-15)
    assert parse_vary("right.shank.mass=3,3.5") == ("right.shank.mass", [3.0, 3.5])


@pytest.mark.parametrize("spec", ["bike.hip_height", "bike.hip_height=a:b:3", "hip_height=0.7", "bike.x=1:2:0"])
def test_bad_vary_spec_is_a_config_error(spec):
    with pytest.raises(ConfigError, match="--vary"):
        parse_vary(spec)


def test_sweep_rows_equal_direct_solves_and_unreachable_saddles_are_skipped():
    outputs = list(sweep(None, ["bike.hip_height=0.70,0.80", "bike.crank_length=0.165,0.175"],
                         solver="reference", workers=2))
    assert [tuple(p.values()) for p, _, _ in outputs] == [(0.70, 0.165), (0.70, 0.175), (0.80, 0.165), (0.80, 0.175)]
    assert [row is None for _, row, _ in outputs] == [False, False, True, True]
    assert "cannot reach the pedal" in outputs[2][2]
    point, row, _ = outputs[1]
    config = pedaling.load_config()
    from dataclasses import replace
    config = replace(config, bike=replace(config.bike, hip_height=0.70, crank_length=0.175))
    result = pedaling.solve(config, "reference")
    assert set(row) == set(SUMMARY_COLUMNS)
    assert row["peak_M_knee_R"] == pytest.approx(np.abs(result["M_knee_R"]).max(), rel=1e-12)
    assert row["mean_M_crank"] == pytest.approx(cycle_mean(result, result["M_crank"]), rel=1e-12)
    assert row["moment_cost"] == pytest.approx(moment_cost(result), rel=1e-12)


def test_sweep_command_writes_one_row_per_solved_combination(tmp_path, capsys):
    out = tmp_path / "sweep.csv"
    code = main(["sweep", "--vary", "bike.hip_height=0.66:0.80:3", "--vary", "bike.crank_length=0.17",
                 "--solver", "reference", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 0 and "2 combination(s) solved, 1 skipped" in captured.out
    assert "skipped bike.hip_height=0.8" in captured.err
    lines = out.read_text().splitlines()
    assert lines[0].split(",")[:3] == ["bike.hip_height", "bike.crank_length", "peak_M_crank"]
    assert len(lines) == 3
