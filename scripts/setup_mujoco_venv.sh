#!/usr/bin/env bash
# Installs MuJoCo from PyPI into the repo's own venv (.venv-mujoco), for the physics bench and the
# MJCF tests. Idempotent: a venv that already imports the pinned version is left alone.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=.venv-mujoco
MUJOCO_VERSION=4.0.1
if [ -x "$VENV/bin/python" ] && "$VENV/bin/python" -c "import mujoco, sys; sys.exit(mujoco.__version__ != '$MUJOCO_VERSION')" 2>/dev/null; then
  exit 0
fi
python3 -m venv "$VENV"
"$VENV/bin/pip" install --quiet --disable-pip-version-check "mujoco==$MUJOCO_VERSION"
"$VENV/bin/python" -c "import mujoco; print('mujoco', mujoco.__version__, 'in', '$VENV')"
