#!/usr/bin/env python3
"""Writes crates/dexgraspbench/tests/fixtures/numpy_grasp.npy with real NumPy, in the layout
DexGraspBench / BODex use: np.save(path, dict) with float32 qpos, float64 obj_pose and a NumPy
float64 obj_scale, plus one extra key. Values are exact in float32 (k/64) so the Rust test can
compare them exactly.

    python3 -m venv /tmp/npyvenv && /tmp/npyvenv/bin/pip install numpy
    /tmp/npyvenv/bin/python scripts/dexgraspbench_npy_fixture.py

With --check FILE it instead loads FILE (e.g. one written by odg-dexgraspbench) with
np.load(allow_pickle=True) and prints its keys, dtypes and shapes.
"""
import os
import sys

import numpy as np


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--check":
        d = np.load(sys.argv[2], allow_pickle=True).item()
        for k, v in d.items():
            print(k, type(v).__name__, getattr(v, "dtype", ""), getattr(v, "shape", ""), v if np.ndim(v) == 0 else v[:3])
        return
    q = np.array([k / 64 for k in range(29)], dtype=np.float32)
    q[3:7] = [1.0, 0.0, 0.0, 0.0]
    squeeze = q.copy()
    squeeze[7:] += 0.125
    data = {
        "obj_pose": np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]),
        "obj_scale": np.float64(0.06),
        "obj_path": "assets/example_object/core_bottle_523cddb320608c09a37f3fc191551700",
        "pregrasp_qpos": q - np.float32(0.0),
        "grasp_qpos": q,
        "squeeze_qpos": squeeze,
        "note": "written by numpy " + np.__version__,
    }
    out = os.path.join(os.path.dirname(__file__), "..", "crates/dexgraspbench/tests/fixtures/numpy_grasp.npy")
    np.save(out, data)
    print("wrote", os.path.normpath(out), "with numpy", np.__version__)


if __name__ == "__main__":
    main()
