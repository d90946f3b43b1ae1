"""The GIL is released during a run, Ctrl-C interrupts a long call, the example script runs."""
import os
import pathlib
import subprocess
import sys
import threading
import time

import sinsalign
from conftest import SEED, SEED_MC, SOURCE_DIR


def test_gil_released_during_align():
    ticks = 0
    stop = threading.Event()

    def count():
        nonlocal ticks
        while not stop.is_set():
            ticks += 1

    th = threading.Thread(target=count)
    th.start()
    try:
        time.sleep(0.01)
        before = ticks
        sinsalign.compare(SEED)  # ~0.1 s of C++
        during = ticks - before
    finally:
        stop.set()
        th.join()
    assert during > 1000  # the counting thread ran while the C++ did


def test_threads_in_parallel_give_the_same_numbers():
    want = sinsalign.align(SEED, seed=3)
    out = [None] * 2
    ths = [threading.Thread(target=lambda i=i: out.__setitem__(i, sinsalign.align(SEED, seed=3)))
           for i in range(2)]
    for th in ths:
        th.start()
    for th in ths:
        th.join()
    assert out == [want, want]


INTERRUPT = r"""
import os, signal, sys, threading, time
import sinsalign
which = sys.argv[1]
threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
t0 = time.monotonic()
try:
    if which == "montecarlo":
        sinsalign.montecarlo(sys.argv[2], runs=100000, seed=1, threads=1)
    else:
        d = {"timing": {}}
        import tomllib
        with open(sys.argv[2], "rb") as f:
            d = tomllib.load(f)
        d["timing"]["duration_s"] = 1.0e5  # a long run: 1e8 ticks
        sinsalign.align(d)
except KeyboardInterrupt:
    print(f"interrupted after {time.monotonic() - t0:.2f} s")
    sys.exit(0)
print("not interrupted")
sys.exit(1)
"""


def run_interrupt(which, scenario):
    p = subprocess.run([sys.executable, "-c", INTERRUPT, which, str(scenario)],
                       capture_output=True, text=True, timeout=120, env=os.environ)
    assert p.returncode == 0, p.stdout + p.stderr
    assert p.stdout.startswith("interrupted after"), p.stdout
    return float(p.stdout.split()[2])


def test_ctrl_c_interrupts_montecarlo():
    assert run_interrupt("montecarlo", SEED_MC) < 5.0


def test_ctrl_c_interrupts_align():
    assert run_interrupt("align", SEED) < 2.0


def test_sweep_azimuth_example(tmp_path):
    out = tmp_path / "sweep.png"
    p = subprocess.run([sys.executable, str(SOURCE_DIR / "examples" / "sweep_azimuth.py"), str(out)],
                       capture_output=True, text=True, timeout=300, env=os.environ)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert len([ln for ln in lines if ln.strip()[:1].isdigit()]) == 12
    assert out.stat().st_size > 10000
    assert pathlib.Path(out).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_threads_calling_every_function_at_once_match_sequential_calls(tmp_path):
    """Six threads, each a different function of the module at the same time (issue 21, F8):
    align, align_increments, compare, montecarlo, check and noise give what a sequential call
    gives, bit for bit (the dicts compare equal, numpy arrays by value)."""
    import numpy as np
    from conftest import run_cli, short_scenario
    path, d = short_scenario(tmp_path)
    sim = sinsalign.simulate(path, seed=2)
    log = tmp_path / "raw.csv"
    run_cli("simulate", path, "--raw", log, "--raw-format", "increments", "--seed", 2)
    calls = {
        "align": lambda: sinsalign.align(path, method="kalman", seed=2),
        "increments": lambda: sinsalign.align_increments(path, sim["t_s"], sim["dtheta_rad"],
                                                         sim["dv_mps"]),
        "compare": lambda: sinsalign.compare(path, seed=2),
        "montecarlo": lambda: sinsalign.montecarlo(SEED_MC, runs=8, seed=4, threads=1),
        "check": lambda: sinsalign.check(d),
        "noise": lambda: sinsalign.noise(log),
    }
    want = {k: f() for k, f in calls.items()}
    for _ in range(2):
        got = {}
        ths = [threading.Thread(target=lambda k=k, f=f: got.__setitem__(k, f()))
               for k, f in calls.items()]
        for th in ths:
            th.start()
        for th in ths:
            th.join()
        assert got.keys() == want.keys()
        for k in want:
            assert got[k] == want[k], k
    assert np.array_equal(sim["dv_mps"], sinsalign.simulate(path, seed=2)["dv_mps"])
