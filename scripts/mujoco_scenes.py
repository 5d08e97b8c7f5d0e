"""Run duet scene plans in MuJoCo on the exported MJCF and write the trajectories.

Called by `duet-train bench physics` (and the MJCF tests) with the venv from
scripts/setup_mujoco_venv.sh. Input: a JSON file {"plans": [{"model": path, "plan": ScenePlan}, ...],
"steps_per_control": n}; output: a JSON list of Trajectory objects (src/sim/scenes.rs), one per plan.
The Rust side scores both engines' trajectories with the same functions.

Usage: python mujoco_scenes.py IN.json OUT.json
       python mujoco_scenes.py --mass MODEL.xml      (prints the model's total mass)
"""

import json
import sys
import time

import mujoco
import numpy as np

CHARS = ("a", "b")


def run_plan(model_path, plan, steps_per_control):
    m = mujoco.MjModel.from_xml_path(model_path)
    d = mujoco.MjData(m)
    dof_names = plan["dof_names"]
    hinge_adr = np.array([[m.joint(f"{c}/{n}").qposadr[0] for n in dof_names] for c in CHARS])
    act_ids = np.array([[m.actuator(f"{c}/{n}").id for n in dof_names] for c in CHARS])
    root_ids = [m.body(f"{c}/Pelvis").id for c in CHARS]
    head_ids = [m.body(f"{c}/Head").id for c in CHARS]

    for ci, c in enumerate(CHARS):
        init = plan["initial"][ci]
        if not plan["pinned"]:
            adr = m.joint(f"{c}/root").qposadr[0]
            x, y, z, w = init["root_quat_xyzw"]
            d.qpos[adr:adr + 3] = init["root_pos"]
            d.qpos[adr + 3:adr + 7] = [w, x, y, z]
        d.qpos[hinge_adr[ci]] = init["hinges"]
    for c, body, kp, kd in plan["gains"]:
        ci = CHARS.index(c)
        for axis in "xyz":
            a = m.actuator(f"{c}/{body}_{axis}").id
            m.actuator_gainprm[a, 0] = kp
            m.actuator_biasprm[a, 1] = -kp
            m.actuator_biasprm[a, 2] = -kd
    mujoco.mj_forward(m, d)

    targets = np.array(plan["targets"], dtype=np.float64)  # [T, 2, 69]
    n = targets.shape[0]
    hinges = np.zeros((n, 2, len(dof_names)))
    root = np.zeros((n, 2, 3))
    head_z = np.zeros((n, 2))
    nonfinite = 0
    start = time.perf_counter()
    for t in range(n):
        d.ctrl[act_ids[0]] = targets[t, 0]
        d.ctrl[act_ids[1]] = targets[t, 1]
        mujoco.mj_step(m, d, nstep=steps_per_control)
        hinges[t, 0] = d.qpos[hinge_adr[0]]
        hinges[t, 1] = d.qpos[hinge_adr[1]]
        root[t] = d.xpos[root_ids]
        head_z[t] = d.xpos[head_ids, 2]
    wall = time.perf_counter() - start
    nonfinite = int((~np.isfinite(hinges)).any(axis=(1, 2)).sum())
    return {
        "hinges": hinges.tolist(),
        "root_pos": root.tolist(),
        "head_z": head_z.tolist(),
        "wall_s": wall,
        "nonfinite": nonfinite,
    }


def main():
    if sys.argv[1] == "--mass":
        m = mujoco.MjModel.from_xml_path(sys.argv[2])
        print(json.dumps({"total_mass": float(m.body_mass.sum()), "nu": int(m.nu), "njnt": int(m.njnt), "nbody": int(m.nbody)}))
        return
    with open(sys.argv[1]) as f:
        job = json.load(f)
    out = [run_plan(p["model"], p["plan"], job["steps_per_control"]) for p in job["plans"]]
    with open(sys.argv[2], "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
