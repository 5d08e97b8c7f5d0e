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
         "cmu_20_02_21_02_link_arms", "cmu_20_11_21_11_high_five", "cmu_22_12_23_12_stumble"]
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
        for which, frame in (("first", 0), ("last", -1)):
            held = {k: np.repeat(v[frame:frame + 1] if frame == 0 else v[-1:], HOLD_FRAMES, axis=0) for k, v in arrays.items()}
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
    (OUT / "manifest.yaml").write_text("# the standing experiment's data: real training clips and held frames (make_held.py)\n"
                                       + yaml.safe_dump({"clips": clips}, sort_keys=False, width=200))
    print(len(clips), "clips")


if __name__ == "__main__":
    main()
