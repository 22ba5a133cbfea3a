#!/usr/bin/env bash
# Every optimizer under every constraint method (planner.constraints) on the four scenarios
# of docs/results.md, "Constraint handling": `agripath compare` with 30 seeded runs each, at
# the scenario's equal budget, then bench/constraints/table.py writes the tables
# (bench/constraints/results.md). Usage: bash bench/constraints/run.sh [--runs N]
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=30
if [[ "${1:-}" == "--runs" ]]; then runs="$2"; fi
cargo build --release -q -p agripath-cli
bin=target/release/agripath
out=target/bench/constraints
mkdir -p "$out"
for scenario in paper spso-christmas scenarios/spso-christmas-metres.toml scenarios/hard-field.toml; do
  name=$(basename "$scenario" .toml)
  for method in penalty feasibility epsilon; do
    rm -rf "$out/$name-$method"
    "$bin" compare "$scenario" --algos pso,cgpso,spso,de,jade,lshade,cmaes --runs "$runs" \
      --no-reference --quiet --set "planner.constraints=\"$method\"" --out "$out/$name-$method" \
      > "$out/$name-$method.txt"
    echo "$name $method: done"
  done
done
python3 bench/constraints/table.py "$out" --out bench/constraints/results.md
