#!/usr/bin/env bash
# Table I with the peers (docs/benchmarks.md, "The peers"): every method on the four default
# scenes and on the scene suite, 60 s a plan, 2 threads, one run (about 8 minutes on 2 cores).
# Usage: benches/peers_table.sh OUT_DIR [BIN]
set -euo pipefail
out=${1:?OUT_DIR}
bin=${2:-target/release/contact-rrt}
mkdir -p "$out"
run() { # name trials limit scene...
  local name=$1 trials=$2 limit=$3; shift 3
  "$bin" bench "$@" --method all --trials "$trials" --threads 2 --time-limit "$limit" \
    --out "$out/$name" --force > "$out/$name.md"
}
run pendulum 100 60 models/pendulum_shelf.xml
run ur5 20 60 models/ur5_paper_shelf.xml
run gantry 20 60 models/gantry_pendulum_3d.xml
run ur5_3d 10 60 models/ur5_paper_shelf_3d.xml
run suite 5 60 tests/scenes
