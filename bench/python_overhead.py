#!/usr/bin/env python3
"""What a dasray.render call costs on top of the library's render() (its own times_ms.total).

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_overhead.py [--repeats 300]

Per case: median wall time of the Python call, median library total, and their difference
(keyword parsing by the CLI's option parser, the worker thread, the cache check, the output
arrays). Reported as medians because the machine is shared.
"""
import argparse
import os
import statistics
import time

import numpy as np

import dasray


def measure(volume, repeats, **options):
    walls, library = [], []
    dasray.render(volume, **options)  # builds the cached tables
    for _ in range(repeats):
        start = time.perf_counter()
        r = dasray.render(volume, **options)
        rgba = r.rgba
        walls.append((time.perf_counter() - start) * 1e3)
        library.append(r.stats["times_ms"]["total"])
        del rgba
    return statistics.median(walls), statistics.median(library), statistics.median(
        w - l for w, l in zip(walls, library))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=300)
    args = parser.parse_args()
    head = dasray.phantom("shepp-logan", 256)
    owned_small = dasray.phantom("shepp-logan", 64)
    array = np.array(head.array)  # a writeable array: each render checks its fingerprint
    wrapped = dasray.Volume(array)
    readonly = array.copy()
    readonly.setflags(write=False)
    wrapped_ro = dasray.Volume(readonly)
    cases = [
        ("phantom 64^3, 16x16, fixed", owned_small, dict(size=(16, 16))),
        ("phantom 256^3, 16x16, das", head, dict(size=(16, 16), mode="das")),
        ("phantom 256^3, 512x512, das", head, dict(size=(512, 512), mode="das")),
        ("numpy 256^3 writeable, 16x16, das", wrapped, dict(size=(16, 16), mode="das")),
        ("numpy 256^3 read-only, 16x16, das", wrapped_ro, dict(size=(16, 16), mode="das")),
    ]
    print(f"load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores, {args.repeats} repeats, medians")
    print(f"{'case':38s} {'python ms':>10s} {'library ms':>11s} {'overhead ms':>12s}")
    for name, volume, options in cases:
        repeats = max(10, args.repeats // 10) if options["size"][0] > 100 else args.repeats
        wall, lib, over = measure(volume, repeats, **options)
        print(f"{name:38s} {wall:10.3f} {lib:11.3f} {over:12.3f}")


if __name__ == "__main__":
    main()
