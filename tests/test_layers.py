"""The core (config, inputs, solvers, results) never imports the visual layer."""

import subprocess
import sys


def test_solving_loads_neither_viz_nor_meshcat_nor_matplotlib():
    code = ("import sys, pedaling; pedaling.solve(pedaling.load_config(), 'pinocchio');"
            " pedaling.solve(pedaling.load_config(), 'reference');"
            " print(sorted(m for m in sys.modules if m.split('.')[0] in ('viz', 'meshcat', 'matplotlib')))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "[]"


def test_the_default_case_loads_neither_scipy_signal_nor_scipy_interpolate():
    """They are for trials and force files only, and take over a second to load: `pedaling
    solve` on the default case should not wait for them."""
    code = ("import sys, pedaling; pedaling.solve(pedaling.load_config(), 'pinocchio');"
            " print(sorted(m for m in sys.modules if m in ('scipy.signal', 'scipy.interpolate')))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "[]"
