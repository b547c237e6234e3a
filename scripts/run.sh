#!/usr/bin/env bash
# Installs what is missing, builds Relume and runs the main job: opens the window on the
# bundled sample probe when a display is there; without one, renders the sample views headless
# into ./relume-views and says where. Extra arguments go to `relume` (e.g. a probe file).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > build.configure.log 2>&1 \
  || { cat build.configure.log; exit 1; }
ninja -C build relume
exec build/app/relume "$@"
