#!/usr/bin/env bash
# The whole test suite, with its set-up: the Python packages of scripts/requirements.txt (used
# by the tests that validate packice's meshes with meshio), then every Rust test.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! python3 -c "import meshio, numpy" 2>/dev/null; then
  echo "installing scripts/requirements.txt"
  python3 -m pip install --quiet --disable-pip-version-check -r scripts/requirements.txt \
    || python3 -m pip install --quiet --disable-pip-version-check --user --break-system-packages \
         -r scripts/requirements.txt
fi
cargo test --release "$@"
