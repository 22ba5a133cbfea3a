#!/usr/bin/env bash
# Large inspection missions: N random points (seeded) over the whole built-in `inspection`
# world (its terrain, keep-out cylinder and scanned obstacles; only its points replaced,
# bench/missions.py), auto on every leg; times the whole plan and reports whether every
# flight keeps its range.
#
#   bash bench/missions.sh [N ...]        (default: 120 500; SEEDS="1 2 3" for point sets)
#
# Written to target/bench/.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -p agripath-cli --quiet
bin=target/release/agripath
out=target/bench
mkdir -p "$out"
"$bin" scenario show inspection > "$out/inspection.toml"
"$bin" scenario show inspection --format json |
  python3 -c "import json, sys; [print(s['path']) for s in json.load(sys.stdin)['obstacles']['scans']]" |
  while read -r scan; do
    cp "crates/agripath-scenario/builtins/$scan" "$out/"
  done
for n in ${@:-120 500}; do
  for seed in ${SEEDS:-1}; do
    python3 bench/missions.py "$out/inspection.toml" "$n" "$seed" > "$out/mission-$n-$seed.toml"
    start=$(date +%s.%N)
    "$bin" plan "$out/mission-$n-$seed.toml" --algo auto --format json --quiet > "$out/mission-$n-$seed.json"
    end=$(date +%s.%N)
    python3 - "$out/mission-$n-$seed.json" "$n" "$seed" "$start" "$end" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
flights = d["mission"]["flights"]
over = sum(1 for f in flights if not f["within_range"])
wall = float(sys.argv[5]) - float(sys.argv[4])
problem = d["mission"].get("problem")
print(f"{sys.argv[2]} points (set {sys.argv[3]}, whole inspection world): {wall:.2f} s wall, "
      f"feasible {d['feasible']}, {len(flights)} flights ({over} over their range), "
      f"{d['length_m'] / 1000:.1f} km, cost {d['cost']['total']:.4f}"
      + (f"; {problem}" if problem else ""))
PY
  done
done
