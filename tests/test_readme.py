"""The README shows what the program does: its summary block is what `pedaling solve` prints."""

import re
import subprocess
import sys

from conftest import PROJECT


def test_readme_summary_block_is_what_pedaling_solve_prints():
    readme = (PROJECT / "README.md").read_text()
    block = re.search(r"`uv run pedaling solve` prints[^\n]*:\n\n```\n(.*?)\n```", readme, re.S).group(1)
    run = subprocess.run([sys.executable, "-m", "pedaling.cli", "solve"], capture_output=True, text=True, cwd=PROJECT)
    assert run.returncode == 0 and run.stderr == ""  # the default warns about nothing
    assert run.stdout.rstrip("\n") == block
