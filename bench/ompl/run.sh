#!/usr/bin/env bash
# agripath's `auto` against OMPL's RRT-Connect, Informed RRT* and BIT* (compiled, Debian's
# libompl-dev) on `paper` and the hard field, same constraints, same machine, same run:
#
#   bash bench/ompl/run.sh [--seeds N]
#
# Installs libompl-dev if it is missing (apt-get; needs root), builds the C++ peer
# (bench/ompl/peer.cpp) into target/bench/, builds agripath (release), checks the peer's
# constraints against agripath on random polylines, and writes bench/ompl/results.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
if [ ! -d /usr/include/ompl-1.5 ]; then
  apt-get install -y -q libompl-dev
fi
mkdir -p target/bench
g++ -O2 -std=c++17 -I/usr/include/ompl-1.5 -I/usr/include/eigen3 bench/ompl/peer.cpp \
  -lompl -o target/bench/ompl-peer
cargo build --release --locked -p agripath-cli --quiet
python3 bench/ompl/compare.py --agripath target/release/agripath --peer target/bench/ompl-peer \
  --out bench/ompl/results.md "$@"
