#!/usr/bin/env bash
# agripath's coverage patterns on the seven comparison fields (bench/coverage/fields/),
# measured independently of the planner's own report by bench/coverage/measure.py, beside
# Fields2Cover 2.1.0's figures on the same fields (bench/coverage/README.md). Writes
# bench/coverage/results.md. Usage: bash bench/coverage/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
venv=target/coverage-venv
if [[ ! -x "$venv/bin/python" ]]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q -r bench/coverage/requirements.txt
fi
cargo build --release -q -p agripath-cli
out=target/bench/coverage
mkdir -p "$out"
for f in north east ee_field_130 nl_gaos nl_parcel us_field1 us_field2; do
  target/release/agripath plan "bench/coverage/fields/$f.toml" --quiet --format json > "$out/$f.json"
done
"$venv/bin/python" bench/coverage/measure.py --table "$out" --out bench/coverage/results.md
