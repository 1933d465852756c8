"""Each metric on an analytic case, and the work balance on riders of ours."""

import math

import numpy as np
import pytest

import pedaling
from pedaling.config import config_from_dict
from pedaling.metrics import (
    crank_power, cycle_mean, index_of_effectiveness, joint_work, left_right_balance, moment_cost,
    pedal_smoothness, summary, torque_effectiveness, work)
from pedaling.result import COLUMNS, Result
from riders import random_riders

N = 3601


def synthetic(**columns) -> Result:
    """One cycle at 60 rpm (q1 from 0 to 2π in 1 s), every other column zero."""
    angle = np.linspace(0.0, 360.0, N)
    base = {name: np.zeros(N) for name in COLUMNS}
    base.update(crank_angle_deg=angle, time_s=angle / 360.0, q1=np.radians(angle), dq1=np.full(N, 2 * math.pi))
    base.update(columns)
    return Result(base)


def tangential(magnitude, side="R"):
    """A pedal force (Fx, Fy) along the spindle's motion, of the given magnitude per frame."""
    q1 = np.radians(np.linspace(0.0, 360.0, N))
    sign = 1.0 if side == "R" else -1.0
    return {f"Fx_{side}": sign * magnitude * np.cos(q1), f"Fy_{side}": -sign * magnitude * np.sin(q1)}


def test_constant_tangential_force_is_fully_effective_smooth_and_one_sided():
    r = synthetic(**tangential(np.full(N, 100.0)))
    assert index_of_effectiveness(r, "R") == pytest.approx(1.0, abs=1e-12)
    assert torque_effectiveness(r, "R") == pytest.approx(1.0, abs=1e-12)
    assert pedal_smoothness(r, "R") == pytest.approx(1.0, abs=1e-12)
    assert left_right_balance(r) == pytest.approx((1.0, 0.0), abs=1e-12)


def test_radial_force_has_zero_index_of_effectiveness():
    q1 = np.radians(np.linspace(0.0, 360.0, N))
    r = synthetic(Fx_R=200 * np.sin(q1), Fy_R=200 * np.cos(q1))  # along the crank
    assert index_of_effectiveness(r, "R") == pytest.approx(0.0, abs=1e-12)


def test_half_wave_push_has_smoothness_one_over_pi_and_push_pull_zero_torque_effectiveness():
    q1 = np.radians(np.linspace(0.0, 360.0, N))
    half = synthetic(**tangential(100 * np.maximum(np.sin(q1), 0.0)))
    assert pedal_smoothness(half, "R") == pytest.approx(1 / math.pi, rel=1e-6)
    assert torque_effectiveness(half, "R") == pytest.approx(1.0, abs=1e-12)
    full = synthetic(**tangential(100 * np.sin(q1)))  # drives, then brakes as much
    assert torque_effectiveness(full, "R") == pytest.approx(0.0, abs=1e-9)


def test_left_pedal_tangent_is_opposite_to_the_right():
    r = synthetic(**tangential(np.full(N, 50.0), "L"))
    assert index_of_effectiveness(r, "L") == pytest.approx(1.0, abs=1e-12)
    assert left_right_balance(r) == pytest.approx((0.0, 1.0), abs=1e-12)


def test_joint_power_and_work_of_a_constant_moment_at_constant_relative_speed():
    # knee_R: thigh still, shank turning at dtheta4 = −2 rad/s → ω_shank − ω_thigh = +2 rad/s
    r = synthetic(M_knee_R=np.full(N, 10.0), dtheta4=np.full(N, -2.0))
    rows = joint_work(r)
    assert rows["knee_R"]["positive"] == pytest.approx(20.0, rel=1e-12)  # 10 N·m · 2 rad/s · 1 s
    assert rows["knee_R"]["negative"] == 0.0 and rows["knee_R"]["share"] == 1.0
    q1 = np.radians(np.linspace(0.0, 360.0, N))
    r = synthetic(M_knee_R=10 * np.sin(q1), dtheta4=np.full(N, -2.0))
    pos, neg = joint_work(r)["knee_R"]["positive"], joint_work(r)["knee_R"]["negative"]
    assert pos == pytest.approx(40 / (2 * math.pi) * 1, rel=1e-6) and neg == pytest.approx(-pos, rel=1e-9)


def test_moment_cost_of_3_4_0_moments_is_5():
    r = synthetic(**{f"M_{j}_{s}": np.full(N, v) for s in "RL" for j, v in (("hip", -3.0), ("knee", 4.0), ("ankle", 0.0))})
    assert moment_cost(r) == pytest.approx(5.0, rel=1e-12)


def test_crank_power_work_and_mean_torque_agree_with_hand_calculation():
    r = synthetic(M_crank=np.full(N, 20.0))
    assert cycle_mean(r, r["M_crank"]) == pytest.approx(20.0)
    assert work(r, crank_power(r)) == pytest.approx((20 * 2 * math.pi, 0.0))  # 1 s at 2π rad/s
    assert summary(r)["mean_crank_power_W"] == pytest.approx(20 * 2 * math.pi)


@pytest.mark.parametrize("raw", random_riders(8, 4), ids=lambda r: f"{r['motion']['cadence_rpm']:.0f}rpm")
def test_summed_joint_work_equals_crank_work_over_a_periodic_cycle(raw):
    """Σ leg-joint work = crank work + ΔE, and ΔE = 0 over a periodic cycle."""
    result = pedaling.solve(config_from_dict(raw), "reference")
    if result["dq1"][0] == 0:
        pytest.skip("static case: no work")
    legs = sum(row["positive"] + row["negative"] for row in joint_work(result).values())
    crank = sum(work(result, crank_power(result)))
    assert legs == pytest.approx(crank, rel=1e-6, abs=1e-9)
