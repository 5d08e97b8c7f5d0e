#!/usr/bin/env bash
# duet-node 10-minute soak (issue 4; not in CI): release build, private network namespace, own domain.
# Last line: one JSON object with the soak figures; exit 1 if a check failed.
set -euo pipefail
# shellcheck source=ros_env.sh
source "$(dirname "${BASH_SOURCE[0]}")/ros_env.sh"
exec unshare -n bash -c 'ip link set lo up && exec "$0" "$@"' \
  "$ROOT/.venv-ros/bin/python" "$ROOT/tests/python/soak_node.py" "$@"
