"""Ctrl-C during a computation raises KeyboardInterrupt within a chunk of cells, leaves nothing
running, and the package keeps working."""

from __future__ import annotations

import _thread
import resource
import signal
import subprocess
import sys
import threading
import time

import pytest

import vorocosm as vc


@pytest.fixture(autouse=True)
def python_sigint_handler():
    """Python's own SIGINT handler (KeyboardInterrupt), also when the test run inherited an
    ignored SIGINT (a shell's background job): then Python keeps SIG_IGN and neither
    ``interrupt_main`` nor a real SIGINT reaches it, whatever the package does."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def test_interrupt_main_stops_cells_promptly():
    pts = vc.poisson(200_000, seed=61)
    t0 = time.perf_counter()
    full = vc.cells(pts)
    t_full = time.perf_counter() - t0
    timer = threading.Timer(0.1 * t_full, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        vc.cells(pts)
    t_int = time.perf_counter() - t0
    timer.join()
    assert t_int < 0.5 * t_full, (t_int, t_full)
    # Nothing keeps computing in the background.
    c0 = cpu()
    time.sleep(0.5)
    assert cpu() - c0 < 0.1
    again = vc.cells(pts[:1000])
    assert len(again) == 1000 and len(full) == 200_000


def test_sigint_in_a_subprocess():
    code = (
        "import signal, sys, vorocosm as vc\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "p = vc.poisson(400_000, seed=62)\n"
        "print('ready', flush=True)\n"
        "try:\n"
        "    vc.cells(p)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(130)\n"
        "print('finished', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    waited = time.perf_counter() - t0
    assert p.returncode == 130 and out.strip() == "interrupted", (p.returncode, out)
    print(f"exited {waited:.2f} s after SIGINT")
