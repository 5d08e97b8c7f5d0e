#!/usr/bin/env bash
# duet-node latency and load benchmark (issue 4): release build, private network namespace, own domain.
# Last line of output: {"control_rate_hz", "tick_jitter_p99_ms", "ref_to_state_p50_ms", "node_latency_p99_ms",
# "lockstep_ref_to_state_p50_ms", "lockstep_ref_to_state_p99_ms",
# "ref_to_state_p99_ms", "fast_mode_realtime_factor"}. Arguments go to tests/python/bench_node.py.
set -euo pipefail
# shellcheck source=ros_env.sh
source "$(dirname "${BASH_SOURCE[0]}")/ros_env.sh"
exec unshare -n bash -c 'ip link set lo up && exec "$0" "$@"' \
  "$ROOT/.venv-ros/bin/python" "$ROOT/tests/python/bench_node.py" "$@"
