#!/usr/bin/env bash
# Installs the built project into a fresh prefix and builds + runs two consumers with find_package:
# consumer/main.cpp (motionflow::core alone) and the README's example program, cut out of
# README.md between its markers `<!-- readme-example: begin -->` and `<!-- readme-example: end -->`
# (fence lines dropped, nothing else changed; motionflow::port), run on a fixture model.
# Usage: install_consumer.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
BUILD="$1" SRC="$2" W="$3"
rm -rf "$W" && mkdir -p "$W"
cmake --install "$BUILD" --prefix "$W/prefix" >/dev/null
test -f "$W/prefix/lib/cmake/motionflow/motionflowConfig.cmake" || test -f "$W/prefix/lib/x86_64-linux-gnu/cmake/motionflow/motionflowConfig.cmake"
test -f "$W/prefix/include/motionflow/port/model_file.hpp"

begin='<!-- readme-example: begin -->' end='<!-- readme-example: end -->'
if [ "$(grep -cxF "$begin" "$SRC/README.md")" != 1 ] || [ "$(grep -cxF "$end" "$SRC/README.md")" != 1 ]; then
  echo "install_consumer: README.md must hold exactly one '$begin' and one '$end' line" >&2
  exit 1
fi
awk -v b="$begin" -v e="$end" '$0 == e { f = 0 } f && !/^```/ { print } $0 == b { f = 1 }' "$SRC/README.md" >"$W/readme_example.cpp"
grep -q 'int main' "$W/readme_example.cpp" || { echo "install_consumer: no program between the README markers" >&2; exit 1; }

cmake -S "$SRC/tests/install/consumer" -B "$W/build" -G Ninja -DCMAKE_PREFIX_PATH="$W/prefix" \
      -DMF_README_EXAMPLE="$W/readme_example.cpp" >"$W/configure.log" 2>&1 || { cat "$W/configure.log"; exit 1; }
cmake --build "$W/build" >"$W/build.log" 2>&1 || { cat "$W/build.log"; exit 1; }
"$W/build/consumer"
"$W/build/readme_example" "$SRC/fixtures/models/manipulator-x-sbc-double.mfm"
