#!/usr/bin/env bash
# Large inspection missions: N random points (seeded) over the built-in `inspection` world,
# each 120 m above the ground, auto on every leg; times the whole plan and reports whether
# every flight keeps its range.
#
#   bash bench/missions.sh [N ...]        (default: 120 500)
#
# The scenario is the built-in's header (space, start, UAV, mission) with its six points
# replaced by the random ones (its scanned obstacles left out); written to target/bench/.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -p agripath-cli --quiet
bin=target/release/agripath
out=target/bench
mkdir -p "$out"
"$bin" scenario show inspection > "$out/inspection.toml"
for n in "${@:-120 500}"; do
  for n1 in $n; do
    python3 - "$out/inspection.toml" "$n1" > "$out/mission-$n1.toml" <<'PY'
import random, sys
text = open(sys.argv[1]).read()
n = int(sys.argv[2])
head = text[: text.index("[[inspection_points]]")]
rng = random.Random(7)
points = "".join(
    f'[[inspection_points]]\nname = "p{i}"\n'
    f"position = [{rng.uniform(500, 19500):.1f}, {rng.uniform(500, 19500):.1f}]\nagl_m = 120.0\n\n"
    for i in range(n)
)
print(head + points, end="")
PY
    start=$(date +%s.%N)
    "$bin" plan "$out/mission-$n1.toml" --format json --quiet > "$out/mission-$n1.json"
    end=$(date +%s.%N)
    python3 - "$out/mission-$n1.json" "$n1" "$start" "$end" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
flights = d["mission"]["flights"]
over = sum(1 for f in flights if not f["within_range"])
wall = float(sys.argv[4]) - float(sys.argv[3])
print(f"{sys.argv[2]} points: {wall:.2f} s wall, feasible {d['feasible']}, "
      f"{len(flights)} flights ({over} over their range), {d['length_m'] / 1000:.1f} km, cost {d['cost']['total']:.4f}")
PY
  done
done
