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
mkdir -p "$out/none" "$out/headland" "$out/headland-r6" "$out/centre"
for f in north east ee_field_130 nl_gaos nl_parcel us_field1 us_field2; do
  scenario="bench/coverage/fields/$f.toml"
  target/release/agripath plan "$scenario" --quiet --format json > "$out/none/$f.json"
  # One headland pass; then a 6 m turn radius with the two passes its turns need.
  sed 's/^swath_m = \(.*\)$/swath_m = \1\nheadland_passes = 1/' "$scenario" > "$out/headland/$f.toml"
  target/release/agripath plan "$out/headland/$f.toml" --quiet --format json > "$out/headland/$f.json"
  sed 's/^swath_m = \(.*\)$/swath_m = \1\nheadland_passes = 2\nturn_radius_m = 6.0/' "$scenario" > "$out/headland-r6/$f.toml"
  target/release/agripath plan "$out/headland-r6/$f.toml" --quiet --format json > "$out/headland-r6/$f.json"
  # No headland, the spray (and the line) ending where the line crosses the edge.
  sed 's/^swath_m = \(.*\)$/swath_m = \1\nline_ends = "centre"/' "$scenario" > "$out/centre/$f.toml"
  target/release/agripath plan "$out/centre/$f.toml" --quiet --format json > "$out/centre/$f.json"
done
"$venv/bin/python" bench/coverage/measure.py --table \
  "Without a headland (stop-and-turn)=$out/none" \
  "Without a headland, line ends at the edge (line_ends = \"centre\")=$out/centre" \
  "One headland pass (headland_passes = 1, stop-and-turn)=$out/headland" \
  "Two headland passes, 6 m turn radius (headland_passes = 2, turn_radius_m = 6)=$out/headland-r6" \
  --out bench/coverage/results.md
