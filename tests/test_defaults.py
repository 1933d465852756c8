"""The embedded default case is what models/derive_defaults.py derives from ../shared/data."""

import subprocess
import sys

import numpy as np
import pytest

import pedaling
from pedaling.closure import knee_flexion
from pedaling.config import PAPER_CONFIG
from pedaling.forces import default_pedal_forces
from conftest import PROJECT, SHARED

needs_shared = pytest.mark.skipif(not (SHARED / "data").is_dir(), reason="../shared/data is absent")


@needs_shared
def test_committed_defaults_are_what_the_derivation_script_makes():
    run = subprocess.run([sys.executable, str(PROJECT / "models" / "derive_defaults.py"), "--check",
                          "--shared", str(SHARED)], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


@needs_shared
def test_fourier_series_reproduces_the_park2022_samples_within_half_a_newton():
    data = np.genfromtxt(SHARED / "data/park2022/left_pedal_mean_sd.csv", delimiter=",", names=True)
    q1 = np.radians(data["crank_angle_deg"])
    F = default_pedal_forces(q1)  # right pedal at its own angle: the same curve
    assert np.abs(F[:, 0] - data["APF_mean_N"]).max() < 0.5
    assert np.abs(F[:, 1] - data["VF_mean_N"]).max() < 0.5
    # the left pedal is the same curve half a turn later
    np.testing.assert_allclose(F[:180, 2:], F[180:360, :2], rtol=0, atol=1e-9)


def test_the_paper_case_hip_height_gives_a_least_knee_flexion_of_30_degrees():
    r = pedaling.solve(pedaling.load_config(PAPER_CONFIG), "reference")
    for shank, thigh in (("theta4", "theta5"), ("theta6", "theta7")):
        least = np.degrees(knee_flexion(r[shank], r[thigh])).min()
        assert least == pytest.approx(30.0, abs=1e-3)


def test_default_mean_crank_torque_matches_the_studys_21_6_Nm(default_config):
    """Shared README: both legs' mean crank torque in Park et al. (2022) is 21.6 N·m."""
    r = pedaling.solve(default_config, "reference")
    assert np.mean(r["M_crank"][:-1]) == pytest.approx(21.6, abs=0.05)
