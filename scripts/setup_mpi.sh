#!/usr/bin/env bash
# Installs Open MPI (and libclang, which the `mpi` crate's bindings are generated with) from Debian's
# packages, for `--features mpi` (docs/cluster.md). Idempotent: nothing is done when mpirun, mpicc and
# libclang are already there. Needs root (CI and the project's machines run as root).
set -euo pipefail
if command -v mpirun >/dev/null && command -v mpicc >/dev/null && ls /usr/lib/llvm-*/lib/libclang.so* >/dev/null 2>&1; then
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends openmpi-bin libopenmpi-dev libclang-dev >/dev/null
mpirun --version | head -1
