#!/usr/bin/env bash
# motionflow: the main job on a fresh machine. Installs the Debian packages, builds what the
# README's lines use (preset "default", build/: the `motionflow` tool and the controller node
# `motionflow-node`; tests/docs checks that the README names no other executable) and reproduces
# the paper's experiments on the bundled fixtures:
#   motionflow eval --train fixtures/demos/train.csv --test fixtures/demos/test.csv --out out/eval
# Tables on the terminal; CSV files and plots (PNG) in out/eval/. Extra arguments are passed to
# `motionflow eval` (e.g. --arm manipulator-x, --clusters 5, --out DIR).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash toolchains/setup.sh
cmake --preset default >/dev/null
cmake --build --preset default -j "$(nproc)" --target motionflow motionflow-node
OUT=out/eval
for a in "$@"; do [ "$a" = "--out" ] && OUT=""; done
exec ./build/apps/motionflow/motionflow eval --train fixtures/demos/train.csv --test fixtures/demos/test.csv \
  ${OUT:+--out "$OUT"} "$@"
