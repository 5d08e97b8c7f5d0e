#!/usr/bin/env python3
"""The choice rule of docs/learning.md over a distillation run's kept candidates (`distill --keep-best N`):
every training clip tracked, every real training clip <= 80 mm (the tracking issue's bar), the
hand-shake <= 56.1 mm (1 mm under policies/mlp-handshake's 57.1), a sway under 0.5 N s standing on the
node's throw-test pose (`raised_arm_pair_100cm`, in no training) and on every held frame it trains on
where the shipped default stands that still (no held frame where the default stands and the candidate
steps), then the lowest mean MPJPE. Prints one line per candidate and
the chosen round. The node's own stillness check stays a step of its own (docs/learning.md): install
the chosen student as policies/progressive and run `bash scripts/test_node.sh -k throw_from_rclpy -s`.

    python3 experiments/distill/choose.py experiments/distill/RUN      (from the repository root)
"""
import json
import subprocess
import sys

import yaml
from pathlib import Path

HANDSHAKE = "cmu_18_01_19_01_handshake"
HANDSHAKE_MAX_MM = 56.1
REAL_MAX_MM = 80.0
DEFAULT = Path("policies/progressive")
SWAY_CLIP = "raised_arm_pair_100cm"
SWAY_MAX_NS = 0.5
TRAIN = Path("target/release/duet-train")


def last_json(args):
    out = subprocess.run([str(TRAIN), "eval", *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def still_sways(policy, data, clips):
    j = last_json(["--policy", str(policy), "--data", data, "--clips", ",".join(clips)])
    return {c["name"]: c["sway_ns"] for c in j["per_clip"] if "sway_ns" in c}


def sway_failures(policy, data, clips, default_sways):
    """The still clips where the candidate sways 0.5 N s or more and the default does not, and its
    sway on the throw-test pose."""
    own = still_sways(policy, data, clips)
    worse = {c: s for c, s in own.items() if s >= SWAY_MAX_NS and default_sways.get(c, 0.0) < SWAY_MAX_NS}
    pose = still_sways(policy, "experiments/standing/manifest.yaml", [SWAY_CLIP])[SWAY_CLIP]
    return worse, pose


def main(run):
    kept = json.loads((run / "candidates.json").read_text())
    record = yaml.safe_load((run / "policy" / "run.yaml").read_text())
    data, clips = record["manifest"], record["clips"]
    default_sways = still_sways(DEFAULT, data, clips)
    rows = []
    for k in sorted(kept, key=lambda k: k["mpjpe_mm"]):
        per = k["per_clip_mm"]
        hs = per[HANDSHAKE]
        worst_real = max(v for c, v in per.items() if c.startswith("cmu_"))
        line = (f"round {k['round']}: success {100 * k['success']:.0f} %, mean {k['mpjpe_mm']:.1f} mm, "
                f"hand-shake {hs:.1f}, worst real {worst_real:.1f}")
        ok = k["success"] == 1.0 and hs <= HANDSHAKE_MAX_MM and worst_real <= REAL_MAX_MM
        if ok:  # the sways cost two evaluations: only where the rest holds
            worse, pose = sway_failures(run / "candidates" / f"round-{k['round']:05d}", data, clips, default_sways)
            ok = not worse and pose < SWAY_MAX_NS
            line += f", throw pose sway {pose:.2f} N s" + "".join(f", {c} {v:.2f} (default {default_sways[c]:.2f})" for c, v in worse.items())
        rows.append((k, ok))
        print(line + ("  <- passes" if ok else ""))
    chosen = next((k for k, ok in rows if ok), None)
    print(f"chosen: round {chosen['round']}" if chosen else "chosen: none passes")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
