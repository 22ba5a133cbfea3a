#!/usr/bin/env bash
# Plans over the real SPSO DEM, exports the plan in every format with `agripath export`,
# and checks the files with real consumers (pymavlink, an XML parser, a JSON parser).
# Usage: tests/consumers/run.sh AGRIPATH_BINARY PYTHON
set -euo pipefail
bin=$1
python=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
scenario=scenarios/spso-christmas-metres.toml
"$bin" plan "$scenario" -q --format json > "$dir/plan.json"
for f in wpl qgc-plan kml geojson csv; do
  "$bin" export "$dir/plan.json" --scenario "$scenario" --to "$f" -o "$dir/mission.$f" --altitude relative 2> "$dir/log.$f"
done
count=$(grep -o '[0-9]* waypoints' "$dir/log.wpl" | cut -d' ' -f1)
"$python" tests/consumers/check_exports.py "$dir/mission.wpl" "$dir/mission.qgc-plan" "$dir/mission.kml" "$dir/mission.geojson" "$count"
