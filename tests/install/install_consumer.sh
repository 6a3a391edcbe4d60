#!/usr/bin/env bash
# Installs the built project into a fresh prefix and builds + runs a consumer with find_package.
# Usage: install_consumer.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
BUILD="$1" SRC="$2" W="$3"
rm -rf "$W" && mkdir -p "$W"
cmake --install "$BUILD" --prefix "$W/prefix" >/dev/null
test -f "$W/prefix/lib/cmake/motionflow/motionflowConfig.cmake" || test -f "$W/prefix/lib/x86_64-linux-gnu/cmake/motionflow/motionflowConfig.cmake"
cmake -S "$SRC/tests/install/consumer" -B "$W/build" -G Ninja -DCMAKE_PREFIX_PATH="$W/prefix" >"$W/configure.log" 2>&1 || { cat "$W/configure.log"; exit 1; }
cmake --build "$W/build" >"$W/build.log" 2>&1 || { cat "$W/build.log"; exit 1; }
"$W/build/consumer"
