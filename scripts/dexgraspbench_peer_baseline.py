#!/usr/bin/env python3
"""Baseline harness: run DexGraspBench's OWN evaluator (its Python code, unmodified, from a
checkout the user provides) on the peer-example grasps, to time it on this machine and to get
its verdicts under the MuJoCo version installed here. Nothing of it is copied into the project;
this script only feeds it the grasps and collects its results.

Setup (outside the repository):
    python3 -m venv /tmp/npyvenv
    /tmp/npyvenv/bin/pip install numpy scipy transforms3d trimesh imageio 'qpsolvers[clarabel]' \
        .deps/wheels/mujoco-3.17.0-*.whl
    # a DexGraspBench checkout, e.g. `git archive` of github.com/JYChen18/DexGraspBench into /tmp/dgb_src

Run:
    /tmp/npyvenv/bin/python scripts/dexgraspbench_peer_baseline.py --dgb /tmp/dgb_src \
        --data ../shared/peer/dexgraspbench-example --workers 2 --out /tmp/dgb_baseline.jsonl [--sim-only]

--sim-only sets its analytic force-closure and penetration/contact metrics to None, so only the
six-direction simulation runs (what odg-dexgraspbench reproduces); without it the full default
`task=eval` configuration runs, as the peer's published timing did. PyTorch is replaced by a stub
module: DexGraspBench's evaluation path does not call it (only default arguments of unused
helpers mention it).
"""
import argparse
import json
import multiprocessing
import os
import sys
import tempfile
import time
import types


def setup_imports(dgb_root):
    torch = types.ModuleType("torch")
    torch.tensor = lambda *a, **k: None
    torch.Tensor = object
    sys.modules["torch"] = torch
    src = os.path.join(dgb_root, "src")
    sys.path.insert(0, src)
    # Import task.eval_func without task/__init__ (it pulls in USD and visualisation modules).
    pkg = types.ModuleType("task")
    pkg.__path__ = [os.path.join(src, "task")]
    sys.modules["task"] = pkg
    import mujoco

    # DexGraspBench (written for MuJoCo 3.3.2) passes 11 weld numbers; MuJoCo 3.17 takes 12
    # (mjNEQDATA = 12). Pad with 0: the compiler fills the 12th for a weld either way (checked:
    # eq_data is identical for 0 and 1).
    n = mujoco.mjNEQDATA if hasattr(mujoco, "mjNEQDATA") else 12
    original = mujoco.MjSpec.add_equality

    def add_equality(self, *args, **kw):
        if "data" in kw and len(kw["data"]) < n:
            kw["data"] = list(kw["data"]) + [0.0] * (n - len(kw["data"]))
        return original(self, *args, **kw)

    mujoco.MjSpec.add_equality = add_equality

    # Its contact loop passes `model.geom(i).bodyid` (a 1-element array in MuJoCo 3.17) to
    # `model.body(...)`, which 3.17 only takes as an int or a name.
    import numpy as np

    original_body = mujoco.MjModel.body

    def body(self, key=""):
        if isinstance(key, np.ndarray):
            key = int(key.reshape(-1)[0])
        return original_body(self, key)

    mujoco.MjModel.body = body


def ns(**kw):
    return types.SimpleNamespace(**kw)


def make_configs(work, hand_xml, sim_only):
    hand = ns(
        xml_path=hand_xml,
        mocap=True,
        exclude_table_contact=None,
        finger_prefix=["rh_ff", "rh_mf", "rh_rf", "rh_lf", "rh_th"],
        valid_body_name=[
            "rh_palm", "rh_ffproximal", "rh_ffmiddle", "rh_ffdistal", "rh_mfproximal", "rh_mfmiddle", "rh_mfdistal",
            "rh_rfproximal", "rh_rfmiddle", "rh_rfdistal", "rh_lfmetacarpal", "rh_lfproximal", "rh_lfmiddle",
            "rh_lfdistal", "rh_thproximal", "rh_thmiddle", "rh_thdistal",
        ],
        tip_body_name=["rh_ffdistal", "rh_mfdistal", "rh_rfdistal", "rh_lfdistal", "rh_thdistal"],
    )
    task = ns(
        max_num=-1,
        obj_mass=0.1,
        miu_coef=[0.6, 0.02],
        debug_render=False,
        debug_viewer=False,
        debug_dir=os.path.join(work, "debug"),
        simulation_metrics=ns(max_pene=0.01, trans_thre=0.05, angle_thre=15),
        analytic_fc_metrics=None if sim_only else ns(contact_tip_only=True, contact_threshold=0.005, type=["qp", "qp_dfc", "q1", "tdg", "dfc"]),
        pene_contact_metrics=None if sim_only else ns(contact_margin=0.01, contact_threshold=0.002),
    )
    return ns(
        setting="fc",
        hand=hand,
        task=task,
        grasp_dir=os.path.join(work, "graspdata"),
        eval_dir=os.path.join(work, "evaluation"),
        succ_dir=os.path.join(work, "succgrasp"),
    )


ARGS = None


def eval_one(params):
    path, configs = params
    from task.eval_func.fc_mocap import fcMocapEval

    fcMocapEval(path, configs).run()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--dgb", required=True)
    p.add_argument("--data", required=True)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--limit", type=int, default=0, help="the first N records only")
    p.add_argument("--spread", type=int, default=0,
                   help="N records spread over the file, the ones `opendexgrasp peer eval --limit N` takes")
    p.add_argument("--out", required=True)
    p.add_argument("--sim-only", action="store_true")
    a = p.parse_args()
    setup_imports(os.path.abspath(a.dgb))
    import numpy as np

    data = os.path.abspath(a.data)
    recs = [json.loads(l) for l in open(os.path.join(data, "grasps.jsonl")) if l.strip()]
    if a.limit:
        recs = recs[: a.limit]
    if a.spread and a.spread < len(recs):
        # PeerData::spread_sample: the k-th of N strides, offset (k*7) mod the stride length.
        total = len(recs)
        recs = [recs[k * total // a.spread + (k * 7) % max((k + 1) * total // a.spread - k * total // a.spread, 1)]
                for k in range(a.spread)]
    work = tempfile.mkdtemp(prefix="dgb_baseline_")
    configs = make_configs(work, os.path.join(data, "hand/right_hand.xml"), a.sim_only)
    paths = []
    for r in recs:
        path = os.path.join(configs.grasp_dir, r["id"] + ".npy")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        np.save(path, {
            "obj_path": os.path.join(data, "objects", r["object"]),
            "obj_scale": r["obj_scale"],
            "obj_pose": np.array(r["obj_pose_xyz_wxyz"]),
            "pregrasp_qpos": np.array(r["pregrasp_qpos"], dtype=np.float32),
            "grasp_qpos": np.array(r["grasp_qpos"], dtype=np.float32),
            "squeeze_qpos": np.array(r["squeeze_qpos"], dtype=np.float32),
        })
        paths.append(path)
    t0 = time.time()
    with multiprocessing.Pool(processes=a.workers) as pool:
        list(pool.imap_unordered(eval_one, [(q, configs) for q in paths]))
    wall = time.time() - t0
    agree = 0
    with open(a.out, "w") as f:
        for r, path in zip(recs, paths):
            e = np.load(path.replace(configs.grasp_dir, configs.eval_dir), allow_pickle=True).item()
            out = {"id": r["id"], "success": bool(e["succ_flag"]), "delta_pos_m": float(e["delta_pos"]), "delta_angle_deg": float(e["delta_angle"])}
            agree += out["success"] == r["dexgraspbench"]["success"]
            f.write(json.dumps(out) + "\n")
    import mujoco

    print(json.dumps({
        "grasps": len(recs), "workers": a.workers, "sim_only": a.sim_only, "wall_s": wall, "grasps_per_s": len(recs) / wall,
        "mujoco": mujoco.__version__, "agreement_with_recorded_verdicts": agree / len(recs),
        "success_rate": sum(1 for l in open(a.out) if json.loads(l)["success"]) / len(recs),
    }))


if __name__ == "__main__":
    main()
