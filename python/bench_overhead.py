#!/usr/bin/python3
"""The overhead of a Python call over the C++ run it wraps (issue 14: under 5 % for the seed).

    PYTHONPATH=build /usr/bin/python3 python/bench_overhead.py [SCENARIO.toml] [--repeats N]

Interleaves sinsalign.align(path) with the same work in plain C++ (load_scenario,
simulate_alignment, alignment_json, dump: what `sinsalign align --json` computes, without the
process start) and prints the median and minimum of each and the overhead. On a loaded machine
the run's own jitter hides the overhead, so the fixed cost of a call is also measured directly on
a 2 s copy of the scenario (0.2 ms of C++) and set against the scenario's C++ time. Not a test:
timing depends on the machine's load.
"""
import argparse
import pathlib
import re
import statistics
import tempfile
import time

import sinsalign

ROOT = pathlib.Path(__file__).resolve().parents[1]


def measure(path, repeats):
    py_t, cpp_t = [], []
    sinsalign.align(path)  # warm up
    for _ in range(repeats):
        t0 = time.perf_counter()
        sinsalign.align(path)
        py_t.append(time.perf_counter() - t0)
        cpp_t += sinsalign._cpp_align_seconds(path, 1)
    return py_t, cpp_t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios" / "seed.toml"))
    ap.add_argument("--repeats", type=int, default=30)
    a = ap.parse_args()
    py_t, cpp_t = measure(a.scenario, a.repeats)
    for name, t in (("python align(path)", py_t), ("C++ simulate_alignment+JSON", cpp_t)):
        print(f"{name:30s} median {statistics.median(t) * 1e3:8.3f} ms   "
              f"min {min(t) * 1e3:8.3f} ms")
    med = statistics.median(py_t) / statistics.median(cpp_t) - 1
    low = min(py_t) / min(cpp_t) - 1
    print(f"overhead: {med * 100:+.2f} % (medians), {low * 100:+.2f} % (minima)")

    text = pathlib.Path(a.scenario).read_text()
    text = re.sub(r"(?m)^duration_s\s*=.*$", "duration_s = 2.0", text)
    text = re.sub(r"(?m)^average_from_s\s*=.*$", "average_from_s = 1.0", text)
    with tempfile.NamedTemporaryFile("w", suffix=".toml") as f:
        f.write(text)
        f.flush()
        tpy, tcpp = measure(f.name, 20 * a.repeats)
    fixed = statistics.median(tpy) - statistics.median(tcpp)
    print(f"fixed cost of a call (2 s scenario, {20 * a.repeats} calls): {fixed * 1e6:.1f} us "
          f"= {fixed / min(cpp_t) * 100:.2f} % of the scenario's fastest C++ run")

if __name__ == "__main__":
    main()
