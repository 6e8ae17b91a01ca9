#!/usr/bin/env python3
"""The cost of calling the core from Python (issue 22): velum.design() wall
time against the time the core measured itself (timings_s.all_attempts: the
designs, their patterns and simulation checks), on the built-in examples of
about 2k faces, best of R runs each.

    PYTHONPATH=build/python python3 bench/python_overhead.py [R (default 5)]

The overhead is the array checks and copies, cleaning the input
(make_surface), design.json and the conversion of the results; the target
is <= 1% of the C++ time.
"""
import sys
import time

import velum


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    print(f"{'example':10} {'faces':>6} {'core s':>8} {'python s':>9} {'overhead':>9}")
    for name in ["dome", "hypar", "wave", "canopy"]:
        m = velum.example(name)
        best = None
        for _ in range(runs):
            t = time.perf_counter()
            d = velum.design(m.V, m.F)
            wall = time.perf_counter() - t
            core = d.to_json()["timings_s"]["all_attempts"]
            if best is None or wall - core < best[1] - best[0]:
                best = (core, wall)
        core, wall = best
        print(f"{name:10} {m.F.shape[0]:>6} {core:8.3f} {wall:9.3f} {100 * (wall - core) / core:8.2f}%")


if __name__ == "__main__":
    main()
