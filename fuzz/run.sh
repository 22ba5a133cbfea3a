#!/usr/bin/env bash
# Fuzzes one of agripath's parsers with libFuzzer on the stable toolchain (no cargo-fuzz or
# nightly needed): coverage instrumentation through stable -C flags, no sanitizer.
#
#   bash fuzz/run.sh TARGET [SECONDS]     TARGET: scenario_toml | geotiff | ascii_grid | srtm | radar_scan | geojson_outline | kml_outline | shapefile_outline | isoxml_outline
#
# With a nightly toolchain and cargo-fuzz, `cd fuzz && cargo +nightly fuzz run TARGET` runs the
# same targets with AddressSanitizer. Crashes are written to fuzz/artifacts/TARGET/.
set -euo pipefail
target=${1:?usage: fuzz/run.sh TARGET [SECONDS]}
seconds=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
triple=$(rustc -vV | sed -n 's/^host: //p')
export RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
 -Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
 -Cllvm-args=-sanitizer-coverage-trace-compares -Cdebug-assertions"
# An explicit --target keeps the instrumentation out of build scripts.
cargo build --release --manifest-path "$here/Cargo.toml" --target "$triple" --bin "$target"
corpus="$here/corpus/$target"
mkdir -p "$corpus" "$here/artifacts/$target"
case "$target" in
  scenario_toml) cp "$here/../crates/agripath-scenario/builtins/"*.toml "$corpus/"
    # The built-in coverage mission takes minutes a run under instrumentation (two fields,
    # 216 headings each, `auto` transits): a small one with every coverage key instead.
    rm -f "$corpus/fields.toml" "$corpus/fields-headland.toml"
    cp "$here/seeds/coverage-small.toml" "$corpus/" ;;
  geotiff) cp "$here/seeds/geotiff-8x8.tif" "$corpus/" ;;   # a whole image within max_len
  ascii_grid) printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\nNODATA_value -9999\n1 2 3\n4 -9999 6\n' > "$corpus/a.asc" ;;
  srtm) printf 'N47E008\0\001\002\003\004' > "$corpus/tile" ;;   # name, mode 0 (a whole tile), samples
  radar_scan) head -200 "$here/../crates/agripath-scenario/builtins/inspection-scan.csv" > "$corpus/scan.csv" ;;
  geojson_outline) printf '\357\273\277{"type": "Feature", "geometry": {"type": "MultiPolygon", "coordinates": [[[[10.4, 52.3], [10.41, 52.3], [10.41, 52.3], [10.41, 52.31], [10.4, 52.3]]], [[[1, 1], [2, 1], [2, 2], [1, 1]]]]}}' > "$corpus/multi.geojson" ;;
  kml_outline) printf '<?xml version="1.0" encoding="ISO-8859-1"?><kml><Placemark><name>Gro\337</name><Polygon><outerBoundaryIs><LinearRing><coordinates>10.4,52.3 <!-- c --> 10.41,52.3 <![CDATA[10.41,52.31]]> 10.4,52.3</coordinates></LinearRing></outerBoundaryIs><innerBoundaryIs><LinearRing><coordinates>10.402,52.302 10.404,52.302 10.404,52.304 10.402,52.302</coordinates></LinearRing></innerBoundaryIs></Polygon></Placemark></kml>' > "$corpus/field.kml" ;;
  shapefile_outline) cp "$here/seeds/field.shp" "$corpus/" ;;   # one clockwise ring, WGS 84
  isoxml_outline) printf '<?xml version="1.0"?><ISO11783_TaskData><PFD A="PFD1" C="F"><PLN A="1"><LSG A="1"><PNT A="2" C="52.3" D="10.4"/><PNT A="2" C="52.3" D="10.41"/><PNT A="2" C="52.31" D="10.41"/></LSG><LSG A="2"><PNT A="2" C="52.302" D="10.402"/><PNT A="2" C="52.302" D="10.404"/><PNT A="2" C="52.304" D="10.404"/><PNT A="2" C="52.302" D="10.402"/></LSG></PLN></PFD></ISO11783_TaskData>' > "$corpus/TASKDATA.XML" ;;
  *) echo "unknown target $target" >&2; exit 2 ;;
esac
max_len=8192
"$here/target/$triple/release/$target" -max_total_time="$seconds" -max_len="$max_len" \
  -rss_limit_mb=4096 -artifact_prefix="$here/artifacts/$target/" "$corpus"
