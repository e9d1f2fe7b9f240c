#!/usr/bin/env python3
"""BVH parse throughput of two common Python loaders over the shared mocap folder, for
comparison with mps (SPEC §6: at least 10x faster). Not part of `make bench` (it needs
PyPI packages):

    python3 -m venv /tmp/pybvh && /tmp/pybvh/bin/pip install bvh bvhio
    /tmp/pybvh/bin/python scripts/bench-python-bvh.py [MOCAP_DIR]

Prints wall and CPU MB/s, median of 3 rounds (bvhio: one round; it reads from disk).
"""
import glob
import os
import sys
import time

mocap = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("MPS_MOCAP_DIR", "../shared/mocap")
files = sorted(glob.glob(os.path.join(mocap, "**", "*.bvh"), recursive=True))
data = {f: open(f).read() for f in files}
mb = sum(len(d) for d in data.values()) / 1e6


def run(name, parse, rounds=3):
    times = []
    frames = 0
    for _ in range(rounds):
        cpu, wall = time.process_time(), time.perf_counter()
        frames = sum(parse(f) for f in files)
        times.append((time.perf_counter() - wall, time.process_time() - cpu))
    times.sort()
    wall, cpu = times[len(times) // 2]
    print(f"{name}: {len(files)} files, {mb:.1f} MB, {frames} frames: "
          f"{mb / wall:.1f} MB/s wall, {mb / cpu:.1f} MB/s CPU")


from bvh import Bvh  # noqa: E402


def bvh_package(f):
    # The package keeps frame values as strings; a user converts them.
    return len([[float(x) for x in frame] for frame in Bvh(data[f]).frames])


run("bvh (Bvh + float conversion)", bvh_package)

import bvhio  # noqa: E402

run("bvhio (readAsBvh)", lambda f: bvhio.readAsBvh(f).FrameCount, rounds=1)
