#!/usr/bin/env bash
# Plans over the real SPSO DEM, exports the plan in every format with `agripath export`,
# and checks the files with real consumers (pymavlink, an XML parser, a JSON parser).
# Then opens the 3D viewer pages of a plan and a comparison in headless Chromium and checks
# that they rendered their traces without a script error.
# Usage: tests/consumers/run.sh AGRIPATH_BINARY PYTHON [CHROMIUM]
set -euo pipefail
bin=$1
python=$2
chromium=${3:-}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
scenario=scenarios/spso-christmas-metres.toml
"$bin" plan "$scenario" -q --format json > "$dir/plan.json"
for f in wpl qgc-plan kml geojson csv; do
  "$bin" export "$dir/plan.json" --scenario "$scenario" --to "$f" -o "$dir/mission.$f" --altitude relative --home start 2> "$dir/log.$f"
done
count=$(grep -o '[0-9]* waypoints' "$dir/log.wpl" | cut -d' ' -f1)
"$python" tests/consumers/check_exports.py "$dir/mission.wpl" "$dir/mission.qgc-plan" "$dir/mission.kml" "$dir/mission.geojson" "$count"

# The built-in inspection mission, anchored somewhere: loiter times become holds.
"$bin" scenario show inspection > "$dir/inspection.toml"
printf '\n[geo]\nhome = [45.0, 7.0, 300.0]\ndatum_amsl_m = 300.0\n' >> "$dir/inspection.toml"
cp crates/agripath-scenario/builtins/inspection-scan.csv "$dir/"
for v in multirotor fixed-wing; do
  "$bin" plan "$dir/inspection.toml" -q --export wpl --export-file "$dir/inspection-$v.wpl" --vehicle "$v" > /dev/null 2>&1
done
mapfile -t holds < <(grep '^loiter_s' "$dir/inspection.toml" | awk '$3 > 0 {print $3}')
"$python" tests/consumers/check_holds.py "$dir/inspection-multirotor.wpl" "$dir/inspection-fixed-wing.wpl" "${holds[@]}"

# Every .plan a ground station would load, through MAVSDK's own plan parser and mission
# protocol to a simulated vehicle (tests/consumers/check_mavsdk.py): the spraying mission's
# flights for ArduPilot (DO_SPRAYER) and for PX4 (a servo), the inspection mission with its
# holds, the single plan above in relative, AMSL and terrain altitudes and for PX4, and the
# coverage mission's flights, without and with a headland.
"$bin" plan scenarios/spraying.toml -q --format json > "$dir/spray.json"
"$bin" export "$dir/spray.json" --to qgc-plan -o "$dir/spray.plan" 2> /dev/null
"$bin" export "$dir/spray.json" --to qgc-plan -o "$dir/spray-px4.plan" --firmware px4 --sprayer servo --servo-channel 10 2> /dev/null
"$bin" export "$dir/spray.json" --to wpl -o "$dir/spray.wpl" 2> /dev/null
"$bin" plan "$dir/inspection.toml" -q --export qgc-plan --export-file "$dir/inspection.plan" > /dev/null 2>&1
for a in amsl terrain; do
  "$bin" export "$dir/plan.json" --scenario "$scenario" --to qgc-plan -o "$dir/single-$a.plan" --altitude "$a" 2> /dev/null
done
"$bin" export "$dir/plan.json" --scenario "$scenario" --to qgc-plan -o "$dir/single-px4.plan" --firmware px4 --end rtl 2> /dev/null
# The built-in coverage mission: one file per flight, the sprayer switched at every swath;
# and the same with a headland pass round every field, pond and pylon (rings sprayed whole).
"$bin" plan fields -q --export qgc-plan --export-file "$dir/fields.plan" > /dev/null 2>&1
"$bin" scenario show fields | sed 's/^swath_m = \(.*\)$/swath_m = \1\nheadland_passes = 1/' > "$dir/headland.toml"
grep -q '^headland_passes = 1' "$dir/headland.toml"
"$bin" plan "$dir/headland.toml" -q --export qgc-plan --export-file "$dir/headland.plan" > /dev/null 2>&1
"$python" tests/consumers/check_mavsdk.py "$dir"/spray-flight-*.plan "$dir"/spray-px4-flight-*.plan "$dir/inspection.plan" \
  "$dir/mission.qgc-plan" "$dir"/single-*.plan "$dir"/fields-flight-*.plan "$dir"/headland-flight-*.plan 2> /dev/null
# pymavlink reads the sprayer items of the WPL flights too.
"$python" - "$dir"/spray-flight-*.wpl <<'PY'
import sys
from pymavlink import mavwp
for path in sys.argv[1:]:
    loader = mavwp.MAVWPLoader()
    n = loader.load(path)
    sprays = [loader.wp(i).param1 for i in range(n) if loader.wp(i).command == 216]
    assert sprays and sprays[0] == 1.0 and sprays[-1] == 0.0, (path, sprays)
    print(f"{path}: {n} items, sprayer {sprays}")
PY

if [ -n "$chromium" ]; then
  "$bin" plan "$scenario" -q --out "$dir/plan" > /dev/null
  "$bin" compare -q --algos pso,cgpso,spso --runs 2 --particles 20 --iterations 10 --no-reference --out "$dir/cmp" > /dev/null
  "$bin" view "$dir/plan/plan.json" --scenario "$scenario" -o "$dir/again.html"
  "$bin" plan inspection -q --particles 20 --iterations 10 --out "$dir/mission" > /dev/null
  "$bin" plan fields -q --particles 20 --iterations 10 --out "$dir/fields" > /dev/null
  pass=0; fail=0
  # plan: terrain, 6 cylinders, the path, start and goal = 9; compare on paper: terrain,
  # 2 radars, 3 cylinders, 3 paths, start and goal = 10; the inspection mission: terrain,
  # 1 cylinder, the scanned obstacles' voxels, the inspection points, the path, start = 6;
  # the coverage mission: terrain, the pylon, the path, the two fields' outlines, the
  # sprayed stretches, start = 7.
  for page in "$dir/plan/view.html:9" "$dir/again.html:9" "$dir/cmp/view.html:10" "$dir/mission/view.html:6" "$dir/fields/view.html:7"; do
    file=${page%:*}; want=${page##*:}
    title=$(timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --use-angle=swiftshader \
      --enable-unsafe-swiftshader --disable-background-networking --disable-component-update \
      --disable-sync --no-first-run --disable-quic --user-data-dir="$dir/chromium" \
      --virtual-time-budget=20000 --dump-dom "file://$file" 2>/dev/null \
      | grep -o '<title>[^<]*</title>' | head -1)
    if [ "$title" = "<title>agripath view: $want traces</title>" ]; then
      pass=$((pass + 1))
    else
      fail=$((fail + 1)); echo "FAILED: $file rendered '$title', expected $want traces"
    fi
  done
  echo "viewer: $pass passed, $fail failed"
  [ "$fail" -eq 0 ]
fi
