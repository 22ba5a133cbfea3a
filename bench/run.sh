#!/usr/bin/env bash
# agripath against pyswarms and mealpy on the same scenario and the same work: one command.
#
#   bash bench/run.sh [--runs N] [--python-runs N] [--scenario NAME]
#
# Builds agripath (release), installs the pinned Python side into bench/.venv, asserts that
# the NumPy port of the cost agrees with `agripath evaluate`, runs every tool and prints the
# table (also written to bench/results.md).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -p agripath-cli --quiet
venv=bench/.venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check -r bench/requirements.txt
"$venv/bin/python" bench/peers.py --agripath target/release/agripath --out bench/results.md "$@"
