#!/usr/bin/env bash
# Regenerates the pictures in docs/img from the built-in `paper` and `inspection` scenarios.
# Usage (from the repository root): bash docs/img/make.sh
set -euo pipefail
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cargo run --release -q -p agripath-cli -- plan -q --out "$tmp/plan" > /dev/null
cargo run --release -q -p agripath-cli -- compare --algos pso,cgpso,spso,de --runs 30 -q --out "$tmp/compare" > /dev/null
for f in environment path-3d top-view profile; do cp "$tmp/plan/$f.png" "docs/img/plan-$f.png"; done
for f in paths-top-view paths-3d convergence cost-boxplot length-boxplot; do cp "$tmp/compare/$f.png" "docs/img/compare-$f.png"; done
cargo run --release -q -p agripath-cli -- plan inspection -q --out "$tmp/mission" > /dev/null
for f in top-view profile; do cp "$tmp/mission/$f.png" "docs/img/mission-$f.png"; done
