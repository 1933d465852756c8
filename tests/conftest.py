import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # tests/riders.py

PROJECT = Path(__file__).resolve().parents[1]
# ../shared beside the project; PEDALING_SHARED points elsewhere (a mutation run's copy of the tree)
SHARED = Path(os.environ.get("PEDALING_SHARED", PROJECT.parent / "shared"))


@pytest.fixture(scope="session")
def default_config():
    import pedaling

    return pedaling.load_config()
