#!/usr/bin/env bash
# Ships a trained run as policies/NAME: the policy directory (weights, spec, run.yaml), its curves and
# metrics, `duet-train eval` on the data recorded in run.yaml (eval.json = the JSON line), and eval.md
# with the table, the budget and the command that trained it.
# Usage: scripts/ship_policy.sh RUN_DIR NAME "TRAIN COMMAND" ["TEST EVAL ARGS"]   (from the repository root)
# With TEST EVAL ARGS (e.g. "--split test --clips composed_kick_vs_wave") the held-out set is evaluated
# too and eval.json is {"train": {...}, "test": {...}}.
set -euo pipefail
run=$1 name=$2 cmd=$3 test_args=${4:-}
bin=${DUET_TRAIN:-target/release/duet-train}
dest=policies/$name
mkdir -p "$dest"
cp "$run/policy/policy.safetensors" "$run/policy/policy.yaml" "$run/policy/run.yaml" "$dest/"
cp "$run/curves.png" "$run/metrics.csv" "$dest/"
"$bin" eval --policy "$dest" --frames "$dest/eval_frames.csv" > "$dest/eval.txt"
tail -n 1 "$dest/eval.txt" > "$dest/eval.json"
if [ -n "$test_args" ]; then
    # shellcheck disable=SC2086 # the test arguments are separate words
    "$bin" eval --policy "$dest" $test_args > "$dest/eval_test.txt"
    python3 -c 'import json,sys; print(json.dumps({"train": json.loads(open(sys.argv[1]).read().strip().splitlines()[-1]), "test": json.loads(open(sys.argv[2]).read().strip().splitlines()[-1])}))' \
        "$dest/eval.txt" "$dest/eval_test.txt" > "$dest/eval.json"
fi
python3 - "$dest" "$cmd" "$test_args" <<'PY'
import csv, json, sys
dest, cmd, test_args = sys.argv[1], sys.argv[2], sys.argv[3]
rows = list(csv.DictReader(open(f"{dest}/metrics.csv")))
last = rows[-1]
per_update = sorted(float(r["rollout_s"]) + float(r["update_s"]) for r in rows)
compute_s = sum(per_update)
median_s = per_update[len(per_update) // 2]
table = open(f"{dest}/eval.txt").read().strip().splitlines()[:-1]
result = json.loads(open(f"{dest}/eval.json").read())
test_section = ""
if test_args:
    result, test = result["train"], result["test"]
    test_table = open(f"{dest}/eval_test.txt").read().strip().splitlines()[:-1]
    test_section = f"""
## Held-out clips

`duet-train eval --policy {dest} {test_args}`:

{chr(10).join(test_table)}

Success {100 * test['success']:.0f}%, MPJPE {test['mpjpe_mm']:.1f} mm over {test['frames']} frames.
"""
open(f"{dest}/eval.md", "w").write(f"""# {dest.split('/')[-1]}: evaluation

`duet-train eval --policy {dest}` (data, split and clips from `run.yaml`):

{chr(10).join(table)}

Success {100 * result['success']:.0f}%, MPJPE {result['mpjpe_mm']:.1f} mm over {result['frames']} frames
(docs/design.md section 5: every clip from its first frame to its end, no resets). Per-frame errors:
`eval_frames.csv`.
{test_section}
## Budget
{int(last['samples']):,} samples (character-steps) in {int(last['update']):,} PPO updates; rollout + update time
{compute_s / 60:.1f} min on the 2-core development machine ({int(last['samples']) / compute_s:.0f} samples/s;
from `metrics.csv`, columns rollout_s and update_s). That total includes the time the machine was shared
with builds and tests (and any pauses); at the median update's pace ({median_s:.2f} s per
{int(last['samples']) // int(last['update']):,}-sample update) the same budget takes {median_s * int(last['update']) / 60:.1f} min.

## How it was trained
```
{cmd}
```
Configuration: `run.yaml` (the full training, task and simulation settings). Curves: `curves.png`.

![training curves](curves.png)
""")
PY
cat "$dest/eval.json"
