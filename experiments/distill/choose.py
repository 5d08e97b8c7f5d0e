#!/usr/bin/env python3
"""The choice rule of docs/learning.md over a distillation run's kept candidates (`distill --keep-best N`):
every training clip tracked, the hand-shake <= 56.1 mm (1 mm under policies/mlp-handshake's 57.1), a
sway under 0.5 N s on every held frame it trains on and standing on the node's throw-test pose
(`raised_arm_pair_100cm`, in no training), then the lowest mean MPJPE. Prints one line per candidate and
the chosen round. The node's own stillness check stays a step of its own (docs/learning.md): install
the chosen student as policies/progressive and run `bash scripts/test_node.sh -k throw_from_rclpy -s`.

    python3 experiments/distill/choose.py experiments/distill/RUN      (from the repository root)
"""
import json
import subprocess
import sys
from pathlib import Path

HANDSHAKE = "cmu_18_01_19_01_handshake"
HANDSHAKE_MAX_MM = 56.1
SWAY_CLIP = "raised_arm_pair_100cm"
SWAY_MAX_NS = 0.5
TRAIN = Path("target/release/duet-train")


def last_json(args):
    out = subprocess.run([str(TRAIN), "eval", *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def sways(policy):
    """The largest sway over the policy's own still training clips, and on the throw-test pose."""
    own = last_json(["--policy", str(policy)])["still"]
    pose = last_json(["--policy", str(policy), "--data", "experiments/standing/manifest.yaml", "--clips", SWAY_CLIP])
    return (own["sway_ns_max"] if own else 0.0), pose["per_clip"][0]["sway_ns"]


def main(run):
    kept = json.loads((run / "candidates.json").read_text())
    rows = []
    for k in sorted(kept, key=lambda k: k["mpjpe_mm"]):
        hs = k["per_clip_mm"][HANDSHAKE]
        line = f"round {k['round']}: success {100 * k['success']:.0f} %, mean {k['mpjpe_mm']:.1f} mm, hand-shake {hs:.1f}"
        ok = k["success"] == 1.0 and hs <= HANDSHAKE_MAX_MM
        if ok:  # the sways cost two evaluations: only where the rest holds
            held, pose = sways(run / "candidates" / f"round-{k['round']:05d}")
            ok = held < SWAY_MAX_NS and pose < SWAY_MAX_NS
            line += f", sway held frames {held:.2f} N s, throw pose {pose:.2f}"
        rows.append((k, ok))
        print(line + ("  <- passes" if ok else ""))
    chosen = next((k for k, ok in rows if ok), None)
    print(f"chosen: round {chosen['round']}" if chosen else "chosen: none passes")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
