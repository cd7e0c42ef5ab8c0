"""The solver runs without the GIL, and Ctrl-C (SIGINT) stops a long synthesis promptly with
KeyboardInterrupt instead of waiting for it to finish."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

import lmisyn
from conftest import PROBLEMS


@pytest.fixture(scope="module")
def twip():
    return lmisyn.load(PROBLEMS / "twip_paper.toml")


def test_the_gil_is_released_while_the_solver_runs(twip):
    ticks = 0
    stop = threading.Event()

    def count():
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    worker = threading.Thread(target=count)
    worker.start()
    try:
        t = time.perf_counter()
        lmisyn.synth(twip, "h2")  # robust H2 over 256 vertices: one large SDP, about 1 s
        seconds = time.perf_counter() - t
    finally:
        stop.set()
        worker.join()
    # A thread that needs the GIL every millisecond kept running during the synthesis (with
    # the GIL held it would have run only at the interpreter's 5 ms switch interval, if at all).
    assert ticks >= 0.3 * seconds / 0.001, (ticks, seconds)


@pytest.fixture
def sigint_raises():
    # A suite started in the background by a non-interactive shell inherits SIGINT ignored, and
    # Python then installs no KeyboardInterrupt handler: install it for the test, as an
    # interactive session has it.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_stops_a_long_synthesis(twip, sigint_raises):
    delay = 0.5
    timer = threading.Timer(delay, lambda: os.kill(os.getpid(), signal.SIGINT))
    t = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        lmisyn.synth(twip, "hinf")  # active vertices: SDPs of ~0.1 s each
    elapsed = time.perf_counter() - t
    timer.cancel()
    # The SDP running when the signal arrives completes (about 0.1 s each here); then the run
    # stops, long before the design would have finished.
    assert elapsed < delay + 1.5, elapsed
    # The interpreter is fine afterwards.
    assert lmisyn.synth(twip, "h2", nominal=True).ok
