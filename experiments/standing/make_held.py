#!/usr/bin/env python3
"""Held-frame clips for the standing experiment (docs/learning.md, "Standing still face to face"):
each training pair's first and last frames held for 3 s, both characters standing still where the
real trial has them, and a manifest of those plus the real training clips they come from.

    .venv-ros/bin/python experiments/standing/make_held.py      (from the repository root)
"""
import json
import struct
from pathlib import Path

import numpy as np
import yaml
from safetensors.numpy import save_file

ROOT = Path(__file__).resolve().parents[2]
OUT = Path(__file__).resolve().parent
PAIRS = ["cmu_18_01_19_01_handshake", "cmu_18_04_19_04_pull", "cmu_18_07_19_07_lead",
         "cmu_20_02_21_02_link_arms", "cmu_20_11_21_11_high_five", "cmu_22_12_23_12_stumble",
         # added 2026-12-18 (a rerun rewrites the earlier files with equal tensors and metadata; the
         # metadata keys may come out in another order, so the committed files were kept as they were)
         "cmu_18_05_19_05_pull_elbow", "cmu_20_09_21_09_ring_around", "cmu_22_08_23_08_hold_hands",
         "cmu_22_13_23_13_pass_soda", "cmu_20_13_21_13_blind_mans_bluff"]
SINGLES = ["cmu_141_16_wave"]
HOLD_FRAMES = 91  # 3 s at 30 Hz


def read_clip(path):
    raw = path.read_bytes()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8:8 + n])
    meta = header.pop("__metadata__", {})
    arrays = {}
    for key, info in header.items():
        start, end = info["data_offsets"]
        assert info["dtype"] == "F32", (path, key, info["dtype"])
        arrays[key] = np.frombuffer(raw[8 + n + start:8 + n + end], np.float32).reshape(info["shape"])
    return arrays, meta


def main():
    manifest = yaml.safe_load((ROOT / "data/manifest.yaml").read_text())
    by_name = {c["name"]: c for c in manifest["clips"]}
    clips = []
    for name in PAIRS + SINGLES:
        entry = dict(by_name[name])
        entry["path"] = f"../../data/{entry['path']}"
        clips.append(entry)
    for name in PAIRS:
        arrays, meta = read_clip(ROOT / "data" / f"{name}.safetensors")
        frames = next(iter(arrays.values())).shape[0]
        # "middle" (added 12-18): a pose from inside the motion, held, as a stream that stops mid-clip gives
        for which, frame in (("first", 0), ("middle", frames // 2), ("last", frames - 1)):
            held = {k: np.repeat(v[frame:frame + 1], HOLD_FRAMES, axis=0) for k, v in arrays.items()}
            held_name = f"held_{which}_{name}"
            m = dict(meta)
            m.update({"synthetic": "true", "description": f"the {which} frame of {name} held for 3 s",
                      "source": f"{meta.get('source', name)} ({which} frame held)"})
            m.pop("retarget", None)
            save_file({k: np.ascontiguousarray(v) for k, v in held.items()}, str(OUT / f"{held_name}.safetensors"), metadata=m)
            entry = dict(by_name[name])
            entry.update({"name": held_name, "path": f"{held_name}.safetensors", "split": "train",
                          "tags": ["interaction", "synthetic", "held"], "frames": HOLD_FRAMES,
                          "duration_s": (HOLD_FRAMES - 1) / 30.0, "synthetic": True,
                          "source": m["source"], "contact_frames": "", "contact_share": 0.0})
            clips.append(entry)
    text = "# the standing experiment's data: real training clips and held frames (make_held.py)\n" + yaml.safe_dump({"clips": clips}, sort_keys=False, width=200)
    (OUT / "manifest.yaml").write_text(rest_pairs(text))
    print(len(yaml.safe_load((OUT / "manifest.yaml").read_text())["clips"]), "clips")



def rest_pair(distance, frames=HOLD_FRAMES, fps=30):
    """Both characters in the humanoid's rest pose (every local rotation identity: the T-pose of BVH
    calibration frames), standing still face to face `distance` m apart."""
    half = distance / 2.0
    yaw_b = [0.0, 0.0, 1.0, 0.0]  # (x, y, z, w): pi about z
    tensors = {}
    for c, x, q in (("a", -half, [0.0, 0.0, 0.0, 1.0]), ("b", half, yaw_b)):
        tensors[f"{c}.root_pos"] = np.tile(np.array([[x, 0.0, 0.96]], np.float32), (frames, 1))
        rots = np.tile(np.array([0.0, 0.0, 0.0, 1.0], np.float32), (frames, 24, 1))
        rots[:, 0] = q
        tensors[f"{c}.local_rot"] = rots
    return tensors


def raised_arm_pair(frames=HOLD_FRAMES):
    """The pose the node's throw test holds (tests/python/duet_ros.py `waving_pair(0.0)`): the rest pose
    1 m apart, a's right shoulder turned 0.8 rad about x. In no training: the offline measure of how still
    a policy stands there (`eval`'s sway figure)."""
    tensors = rest_pair(1.0, frames)
    s = np.sin(0.4)
    tensors["a.local_rot"][:, 20] = [s, 0.0, 0.0, np.cos(0.4)]  # R_Shoulder (body 20 of docs/design.md section 2)
    return tensors


ARM_BODIES = list(range(14, 24))  # L_Thorax .. R_Hand (docs/design.md section 2)


def arm_pose_pair(rng, distance, frames=HOLD_FRAMES):
    """The rest pose `distance` m apart with each character's arms (thorax to hand) as in a random frame
    of a random real training clip: natural arm poses on a still stance, held. Both characters' arms are
    drawn apart."""
    tensors = rest_pair(distance, frames)
    for c in ("a", "b"):
        name = (PAIRS + SINGLES)[rng.integers(len(PAIRS) + len(SINGLES))]
        arrays, _ = read_clip(ROOT / "data" / f"{name}.safetensors")
        who = c if f"{c}.local_rot" in arrays else "a"
        rots = arrays[f"{who}.local_rot"]
        frame = int(rng.integers(rots.shape[0]))
        tensors[f"{c}.local_rot"][:, ARM_BODIES] = rots[frame, ARM_BODIES]
    return tensors


def add_generated(clips, template, name, tensors, meta):
    """Writes a generated still clip (no contact) and adds its manifest entry, made from `template`."""
    save_file(tensors, str(OUT / f"{name}.safetensors"), metadata=meta)
    entry = dict(template)
    entry.update({"name": name, "path": f"{name}.safetensors", "tags": ["interaction", "synthetic", "held"],
                  "source": meta["source"], "licence": meta["licence"], "contact_kinds": ["none"], "penetration_max_mm": 0.0})
    clips.append(entry)


def arm_pose_pairs(clips, template, count=8, seed=18):
    """Held arm poses (added 12-18, evening): for training a student to stand still whatever its arms
    hold (the node's `hold` keeps the last streamed frame); 1.2-1.6 m apart so the arms stay clear."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        distance = float(np.round(rng.uniform(1.2, 1.6), 2))
        name = f"arm_pose_pair_{k}"
        meta = {"fps": "30", "source": "generated: the rest pose with arm poses of real training frames",
                "licence": "generated by duet; arm rotations from CMU frames (CMU terms)", "synthetic": "true",
                "description": f"rest-pose legs, real arm poses, still, face to face {distance} m apart", "format": "duet-clip-1"}
        add_generated(clips, template, name, arm_pose_pair(rng, distance), meta)


# The still clips the default of 12-18 evening trains on (3 s each) and the throw-test pose, held 10 s.
LONG_HOLDS = ["held_first_cmu_18_01_19_01_handshake", "held_first_cmu_18_04_19_04_pull",
              "held_last_cmu_18_07_19_07_lead", "held_last_cmu_20_02_21_02_link_arms",
              "held_first_cmu_20_11_21_11_high_five", "held_last_cmu_20_11_21_11_high_five",
              "held_last_cmu_22_12_23_12_stumble", "rest_pose_pair_80cm", "rest_pose_pair_120cm",
              "rest_pose_pair_160cm", "raised_arm_pair_100cm"]
LONG_FRAMES = 301  # 10 s at 30 Hz


def long_holds(clips):
    """10 s versions of the 3 s still clips (added 12-18, evening): the node's `hold` keeps a frame for as
    long as no reference comes, and a policy that stands 3 s on a frame can still fall later (the default
    on the lead's last frame falls near 7.5 s). Made as measures; the ten of training frames teach the
    default of 12-18 night (docs/learning.md), the throw pose's stays in no training."""
    by_name = {c["name"]: c for c in clips}
    for name in LONG_HOLDS:
        arrays, meta = read_clip(OUT / f"{name}.safetensors")
        held = {k: np.ascontiguousarray(np.repeat(v[:1], LONG_FRAMES, axis=0)) for k, v in arrays.items()}
        m = dict(meta)
        m["description"] = f"{meta.get('description', name)}; held 10 s"
        long_name = f"long_{name}"
        save_file(held, str(OUT / f"{long_name}.safetensors"), metadata=m)
        entry = dict(by_name[name])
        entry.update({"name": long_name, "path": f"{long_name}.safetensors", "frames": LONG_FRAMES,
                      "duration_s": (LONG_FRAMES - 1) / 30.0})
        clips.append(entry)


def rest_pairs(manifest_text):
    """Rest-pose pairs at 0.8, 1.2 and 1.6 m, added to the manifest, and the throw test's pose."""
    clips = yaml.safe_load(manifest_text)["clips"]
    template = next(c for c in clips if c["name"].startswith("held_first_cmu_18_01"))
    for d in (0.8, 1.2, 1.6):
        name = f"rest_pose_pair_{int(round(d * 100))}cm"
        meta = {"fps": "30", "source": "generated: the humanoid's rest pose", "licence": "generated by duet (no third-party data)",
                "synthetic": "true", "description": f"both characters in the rest pose, still, face to face {d} m apart", "format": "duet-clip-1"}
        add_generated(clips, template, name, rest_pair(d), meta)
    # added 12-18 (evening): a measure, in no training
    name = "raised_arm_pair_100cm"
    meta = {"fps": "30", "source": "generated: the pose of the node's throw test (waving_pair(0.0))",
            "licence": "generated by duet (no third-party data)", "synthetic": "true",
            "description": "both in the rest pose 1 m apart, a's right arm raised 0.8 rad, still", "format": "duet-clip-1"}
    add_generated(clips, template, name, raised_arm_pair(), meta)
    arm_pose_pairs(clips, template)
    long_holds(clips)
    return "# the standing experiment's data: real training clips, held frames and rest-pose pairs (make_held.py)\n" + yaml.safe_dump({"clips": clips}, sort_keys=False, width=200)


if __name__ == "__main__":
    main()
