"""Many solves on Dask: a sweep through a real scheduler and two workers on localhost survives
a killed worker with every row, an interrupted sweep resumed gives the uninterrupted output."""

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

DASK = Path(sys.executable).parent / "dask"
VARY = ["--vary", "bike.hip_height=0.62:0.70:41", "--vary", "bike.crank_length=0.160:0.180:15"]  # 615


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _sweep(*args, cwd=None):
    return [sys.executable, "-m", "pedaling.cli", "sweep", *VARY, *args]


def _rows(path: Path) -> int:
    try:
        return max(0, len(path.read_text().splitlines()) - 1)
    except FileNotFoundError:
        return 0


def _wait_for_rows(path: Path, count: int, process, seconds: float = 60.0) -> None:
    deadline = time.monotonic() + seconds
    while _rows(path) < count:
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no rows came"
        time.sleep(0.02)


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "sweep.csv"
    run = subprocess.run(_sweep("--workers", "1", "--out", str(out)), capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    return out.read_text()


@pytest.mark.skipif(not DASK.exists(), reason="the dask command is not installed")
def test_a_sweep_on_a_real_scheduler_completes_every_row_when_a_worker_is_killed(tmp_path, local_run):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    scheduler = subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], **quiet)
    workers = [subprocess.Popen([str(DASK), "worker", address, "--nthreads", "1", "--no-dashboard",
                                 "--host", "127.0.0.1"], **quiet) for _ in range(2)]
    try:
        out = tmp_path / "sweep.csv"
        sweep = subprocess.Popen(_sweep("--scheduler", address, "--out", str(out)), stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        _wait_for_rows(out.with_name("sweep.csv.partial"), 20, sweep)
        os.killpg(workers[0].pid, signal.SIGKILL)  # the worker and its nanny, mid-run
        stdout, stderr = sweep.communicate(timeout=300)
        assert sweep.returncode == 0, stderr
        assert "1 worker(s) left the cluster during the run" in stderr and "every result is in" in stderr
        assert _rows(out.with_name("sweep.csv.partial")) == 0 and out.read_text() == local_run
        assert len(local_run.splitlines()) == 616
    finally:
        for process in (*workers, scheduler):
            try:
                os.killpg(process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            process.wait()


def test_an_interrupted_sweep_resumed_gives_the_uninterrupted_output(tmp_path, local_run):
    out = tmp_path / "sweep.csv"
    partial = out.with_name("sweep.csv.partial")
    sweep = subprocess.Popen(_sweep("--workers", "1", "--out", str(out)), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    _wait_for_rows(partial, 100, sweep)
    sweep.send_signal(signal.SIGINT)
    _, stderr = sweep.communicate(timeout=60)
    assert sweep.returncode == 130 and "--resume goes on" in stderr
    kept = _rows(partial)
    assert 100 <= kept < 615 and not out.exists()
    resumed = subprocess.run(_sweep("--workers", "1", "--out", str(out), "--resume"), capture_output=True, text=True,
                             timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{kept} kept from before" in resumed.stdout
    assert out.read_text() == local_run and not partial.exists()
