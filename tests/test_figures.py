"""`pedaling plot` and `pedaling compare-trials` write figures that open, and a metrics table."""

import numpy as np
import pytest
from matplotlib.image import imread

import pedaling
from pedaling.cli import main
from pedaling.config import DEFAULT_CONFIG

FIGURES = ("kinematics_R", "kinematics_L", "anatomical_moments_R", "anatomical_moments_L",
           "joint_torques", "joint_powers", "pedal_clock")


def _opens(folder):
    for name in FIGURES:
        png = imread(folder / f"{name}.png")
        assert png.shape[0] > 400 and png.shape[1] > 400 and png[..., :3].std() > 0.05  # not blank
        assert (folder / f"{name}.pdf").read_bytes().startswith(b"%PDF")


def test_plot_writes_every_figure_as_png_and_pdf(tmp_path, capsys):
    assert main(["plot", "--solver", "reference", "--out", str(tmp_path)]) == 0
    _opens(tmp_path)


def test_compare_trials_overlays_two_configs_and_tabulates_the_difference(tmp_path, capsys):
    higher = tmp_path / "higher.toml"
    base = pedaling.load_config()
    higher.write_text(f"[bike]\nhip_height = {base.bike.hip_height + 0.02!r}\n")
    out = tmp_path / "cmp"
    assert main(["compare-trials", str(DEFAULT_CONFIG), str(higher), "--solver", "reference", "--out", str(out)]) == 0
    _opens(out)
    lines = (out / "metrics.csv").read_text().splitlines()
    assert lines[0] == "metric,default,higher,higher - default,higher change %"
    rows = {line.split(",")[0]: [float(v) for v in line.split(",")[1:]] for line in lines[1:]}
    a, b, diff, pct = rows["moment_cost_Nm"]
    assert diff == b - a and pct == pytest.approx(100 * (b - a) / a, rel=1e-12) and a != b
    assert 0 < rows["balance_R_pct"][0] < 100  # a percentage, as everywhere
    # the same pedal forces at the same cadence do the same crank work whatever the saddle
    assert rows["crank_work_J"][2] == pytest.approx(0.0, abs=1e-9)
    assert rows["index_of_effectiveness_R"][2] == pytest.approx(0.0, abs=1e-12)


def test_compare_trials_takes_a_trial_with_its_sd_bands(tmp_path, capsys):
    from pedaling.forces import default_pedal_forces

    t = np.arange(0.0, 4.2, 2e-3)
    q1 = 2 * np.pi * t * (1 + 0.02 * np.sin(t)) - 0.3
    F = default_pedal_forces(q1) + np.random.default_rng(1).normal(0, 3.0, (t.size, 4))
    trial = tmp_path / "session.csv"
    np.savetxt(trial, np.column_stack((t, np.degrees(q1) % 360, F)), delimiter=",", comments="",
               header="time_s,crank_angle_deg,Fx_R,Fy_R,Fx_L,Fy_L")
    out = tmp_path / "cmp"
    assert main(["compare-trials", str(DEFAULT_CONFIG), str(trial), "--solver", "reference", "--out", str(out)]) == 0
    _opens(out)
    assert "mean_crank_power_W" in capsys.readouterr().out
