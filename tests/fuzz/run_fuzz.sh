#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang in build-fuzz and runs each for SECONDS (default 600),
# one after the other (PARALLEL=1: both at once, one job each).
#
#   tests/fuzz/run_fuzz.sh [SECONDS]
#
# Corpus dirs live in build-fuzz/ (never tracked): corpus-bvh seeded with the real BVH clips and
# the malformed corpus, corpus-asf-amc with each .asf + "\n@@\n" + its .amc, and the malformed
# ASF/AMC files, corpus-gltf with the small shared .glb files and a data:-URI .gltf. Real clips are 0.2-3 MB; libFuzzer mutates large inputs slowly, so seeds are cut
# to their first 64 KB (the whole hierarchy plus some hundred frame rows) and -max_len=65536:
# every parser path is reachable within that, and the chunked streaming of loadBvh (not reachable
# from parseBvh anyway) is covered by the unit tests with small chunk sizes.
# Crashes are written to build-fuzz/artifacts/; logs to build-fuzz/fuzz_*.log.
set -euo pipefail
SECONDS_EACH="${1:-600}"
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$ROOT/build-fuzz"
MOCAP="${KEYPOSE_MOCAP_DIR:-$ROOT/../shared/mocap}"
MAXLEN=65536

CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DKEYPOSE_FUZZ=ON -DKEYPOSE_GUI=OFF -DKEYPOSE_BENCH=OFF >/dev/null
cmake --build "$BUILD" -j2 --target fuzz_bvh fuzz_asf_amc fuzz_gltf

mkdir -p "$BUILD/corpus-bvh" "$BUILD/corpus-asf-amc" "$BUILD/artifacts"
for f in "$MOCAP"/bvh/*.bvh "$MOCAP"/bvh-other/*.bvh; do
    [ -f "$f" ] && head -c "$MAXLEN" "$f" > "$BUILD/corpus-bvh/seed-$(basename "$f")"
done
cp "$ROOT"/tests/data/malformed/*.bvh "$ROOT"/tests/data/bvh/*.bvh "$BUILD/corpus-bvh/"
for amc in "$MOCAP"/asf-amc/*.amc; do
    [ -f "$amc" ] || continue
    base="$(basename "$amc" .amc)"
    asf="$MOCAP/asf-amc/${base%%_*}.asf"
    [ -f "$asf" ] || continue
    { cat "$asf"; printf '\n@@\n'; head -c 40000 "$amc"; } | head -c "$MAXLEN" \
        > "$BUILD/corpus-asf-amc/seed-$base"
done
cp "$ROOT"/tests/data/malformed/*.asf "$ROOT"/tests/data/malformed/*.amc "$BUILD/corpus-asf-amc/"
cp "$ROOT"/tests/data/asf/tiny.asf "$BUILD/corpus-asf-amc/"
# glTF: the shared .glb files under 64 KB, and RiggedSimple as .gltf JSON with a data: URI (the
# harness refuses external buffer files).
GLTF="$MOCAP/../formats/gltf"
mkdir -p "$BUILD/corpus-gltf"
for f in "$GLTF"/RiggedSimple.glb "$GLTF"/RiggedFigure.glb; do
    [ -f "$f" ] && cp "$f" "$BUILD/corpus-gltf/"
done
[ -f "$GLTF/RiggedSimple.glb" ] && python3 - "$GLTF/RiggedSimple.glb" "$BUILD/corpus-gltf/RiggedSimple.gltf" <<'PY'
import base64, json, struct, sys
b = open(sys.argv[1], "rb").read()
n = struct.unpack("<I", b[12:16])[0]
doc = json.loads(b[20:20 + n])
m = struct.unpack("<I", b[20 + n:24 + n])[0]
doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(b[28 + n:28 + n + m]).decode()
open(sys.argv[2], "w").write(json.dumps(doc))
PY

run() {  # name dict corpus
    local rc=0
    "$BUILD/tests/fuzz/$1" "$BUILD/$3" -dict="$ROOT/tests/fuzz/$2" -max_total_time="$SECONDS_EACH" \
        -rss_limit_mb=2048 -max_len="$MAXLEN" -timeout=10 -print_final_stats=1 \
        -artifact_prefix="$BUILD/artifacts/$1-" >"$BUILD/$1.log" 2>&1 || rc=$?
    echo "$1: exit $rc — $(grep -E '^#[0-9]+.*(DONE|pulse)' "$BUILD/$1.log" | tail -1)"
    grep -E 'stat::number_of_executed_units|stat::peak_rss_mb' "$BUILD/$1.log" || true
}
if [ "${PARALLEL:-0}" = 1 ]; then
    run fuzz_bvh bvh.dict corpus-bvh &
    run fuzz_asf_amc asf_amc.dict corpus-asf-amc &
    wait
    run fuzz_gltf gltf.dict corpus-gltf
else
    run fuzz_bvh bvh.dict corpus-bvh
    run fuzz_asf_amc asf_amc.dict corpus-asf-amc
    run fuzz_gltf gltf.dict corpus-gltf
fi
ls "$BUILD/artifacts"
