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
variants="defaults defaults-r5 none old headland-cover"
for v in $variants; do mkdir -p "$out/$v"; done
for f in north east ee_field_130 nl_gaos nl_parcel us_field1 us_field2; do
  scenario="bench/coverage/fields/$f.toml"
  add() { sed "s/^swath_m = \(.*\)$/swath_m = \1\n$1/" "$scenario"; }
  # The defaults: the scenario names only the outline, swath, height, speed (and radius).
  cp "$scenario" "$out/defaults/$f.toml"
  add 'turn_radius_m = 5.0' > "$out/defaults-r5/$f.toml"
  # No headland (the spray still kept inside); the old defaults; the old headland.
  add 'headland_passes = 0' > "$out/none/$f.toml"
  add 'headland_passes = 0\nline_ends = "cover"' > "$out/old/$f.toml"
  add 'line_ends = "cover"' > "$out/headland-cover/$f.toml"
  for v in $variants; do
    target/release/agripath plan "$out/$v/$f.toml" --quiet --format json > "$out/$v/$f.json"
  done
done
# Fields beyond the seven (bench/coverage/extra/): the defaults and the old defaults.
mkdir -p "$out/extra" "$out/extra-old"
for f in l-pond u comb star ponds pylon trapezoid; do
  scenario="bench/coverage/extra/$f.toml"
  cp "$scenario" "$out/extra/$f.toml"
  sed 's/^swath_m = \(.*\)$/swath_m = \1\nheadland_passes = 0\nline_ends = "cover"/' "$scenario" > "$out/extra-old/$f.toml"
  for v in extra extra-old; do
    target/release/agripath plan "$out/$v/$f.toml" --quiet --format json > "$out/$v/$f.json"
  done
done
"$venv/bin/python" bench/coverage/measure.py --table \
  "The defaults (one headland pass, line_ends = \"inside\", stop-and-turn)=$out/defaults" \
  "The defaults with a 5 m turn radius (turn_radius_m = 5)=$out/defaults-r5" \
  "No headland (headland_passes = 0; the spray kept inside)=$out/none" \
  "The old defaults (headland_passes = 0, line_ends = \"cover\")=$out/old" \
  "One headland pass, the old swath ends (line_ends = \"cover\")=$out/headland-cover" \
  "extra:Fields beyond the seven, the defaults (bench/coverage/extra/)=$out/extra" \
  "extra:Fields beyond the seven, the old defaults=$out/extra-old" \
  --out bench/coverage/results.md
