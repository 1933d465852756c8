"""Solving in chunks (solve.solve_in_chunks) gives the same table as solving all frames at once."""

import numpy as np
import pytest

import pedaling
from pedaling.motion import constant_cadence
from pedaling.solve import COLUMNS, make_solver, pedal_forces_for, solve_in_chunks


@pytest.mark.parametrize("solver", pedaling.SOLVERS)
def test_chunked_solution_equals_the_one_piece_solution_and_reports_progress(default_config, solver):
    config = default_config.with_motion(step_deg=0.25)  # 1441 frames
    motion = constant_cadence(config)
    forces = pedal_forces_for(config, motion)
    run = make_solver(config, solver)
    whole = run(motion, forces)
    calls = []
    chunked = solve_in_chunks(run, motion, forces, chunk=500, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(500, 1441), (1000, 1441), (1441, 1441)]
    assert chunked.solver == whole.solver == solver
    for name in COLUMNS:
        # measured: equal to the bit; 1e-12 leaves BLAS free to block products by chunk size
        np.testing.assert_allclose(chunked[name], whole[name], rtol=0, atol=1e-12, err_msg=name)
