#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang in build-fuzz and runs each for SECONDS (default 600),
# one after the other (PARALLEL=1: two at once, one job each), at nice 10 so builds go first.
#
#   tests/fuzz/run_fuzz.sh [SECONDS] [HARNESS...]     (default: every harness)
#   MERGE=1 tests/fuzz/run_fuzz.sh 0 fuzz_truth       (only minimise into tests/data/fuzz)
#
# fuzz_truth, fuzz_edits, fuzz_role_mappings, fuzz_edit_script and fuzz_analyze start from their
# committed corpus tests/data/fuzz/<harness>/ (hand-made seed-* files from make_seeds.py plus
# what earlier runs kept) and work in build-fuzz/corpus-<harness>. With MERGE=1 each run ends
# with a libFuzzer set-cover merge of both into a fresh folder whose files replace the non-seed
# files of tests/data/fuzz/<harness>/ (only inputs that add an edge); commit the result, the
# corpus test (tests/core/test_fuzz_corpus.cpp) replays it in every build.
#
# Corpus dirs live in build-fuzz/ (never tracked): corpus-c3d seeded with ../shared/formats/c3d
# cut to 64 KB, corpus-bvh seeded with the real BVH clips and
# the malformed corpus, corpus-asf-amc with each .asf + "\n@@\n" + its .amc, and the malformed
# ASF/AMC files, corpus-gltf with the shared .glb files under 64 KB and RiggedSimple as a
# data:-URI .gltf (the harness refuses external buffer files). Real clips are 0.2-3 MB;
# libFuzzer mutates large inputs slowly, so seeds are cut
# to their first 64 KB (the whole hierarchy plus some hundred frame rows) and -max_len=65536:
# every parser path is reachable within that, and the chunked streaming of loadBvh (not reachable
# from parseBvh anyway) is covered by the unit tests with small chunk sizes.
# Crashes are written to build-fuzz/artifacts/; logs to build-fuzz/fuzz_*.log.
set -euo pipefail
SECONDS_EACH="${1:-600}"
shift || true
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$ROOT/build-fuzz"
MOCAP="${KEYPOSE_MOCAP_DIR:-$ROOT/../shared/mocap}"
MAXLEN=65536
ALL=(fuzz_bvh fuzz_asf_amc fuzz_c3d fuzz_gltf fuzz_truth fuzz_edits fuzz_role_mappings
    fuzz_edit_script fuzz_analyze fuzz_fbx)
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=("${ALL[@]}")

CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DKEYPOSE_FUZZ=ON -DKEYPOSE_GUI=OFF -DKEYPOSE_BENCH=OFF >/dev/null
cmake --build "$BUILD" -j2 --target "${TARGETS[@]}"

mkdir -p "$BUILD/corpus-bvh" "$BUILD/corpus-asf-amc" "$BUILD/corpus-c3d" "$BUILD/artifacts"
for f in "$MOCAP"/../formats/c3d/*.c3d; do
    [ -f "$f" ] && head -c "$MAXLEN" "$f" > "$BUILD/corpus-c3d/seed-$(basename "$f")"
done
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

# Minimises tests/data/fuzz/NAME + build-fuzz/corpus-NAME into tests/data/fuzz/NAME (seeds kept).
merge() {
    local name=$1 kept="$ROOT/tests/data/fuzz/$1" fresh="$BUILD/merged-$1"
    rm -rf "$fresh" && mkdir -p "$fresh"
    # A greedy minimum set cover of the edges (-use_counters=0: hit-count variants of one edge
    # are not kept). fuzz_truth after 3.8 M runs: -merge=1 kept 1,523 files, -set_cover_merge
    # 810, with -use_counters=0 173 (23 KB): the corpus test stays small and fast.
    nice -n 10 "$BUILD/tests/fuzz/$name" -set_cover_merge=1 -use_counters=0 -max_len=4096 \
        -timeout=10 -rss_limit_mb=2048 \
        "$fresh" "$kept" "$BUILD/corpus-$name" >"$BUILD/$name.merge.log" 2>&1
    find "$kept" -type f ! -name 'seed-*' -delete
    local seeds
    seeds="$(cd "$kept" && sha1sum seed-* | cut -d' ' -f1)"
    for f in "$fresh"/*; do
        [ -f "$f" ] || continue
        grep -qx "$(sha1sum "$f" | cut -d' ' -f1)" <<<"$seeds" || cp "$f" "$kept/"
    done
    echo "$name: corpus $(ls "$kept" | wc -l) files, $(du -sk "$kept" | cut -f1) KB"
}

run() {  # name dict corpus maxlen
    local rc=0
    if [ "$SECONDS_EACH" -gt 0 ]; then
        # -max_total_time is wall time; on shared cores CPU_SECONDS=N instead stops the run
        # (SIGINT: libFuzzer prints its final stats) once it has had N CPU seconds, with
        # SECONDS as the wall-time cap. The CPU seconds each run got are logged either way.
        /usr/bin/time -f "cpu_seconds: %U user + %S system" -o "$BUILD/$1.cpu" \
            nice -n 10 "$BUILD/tests/fuzz/$1" "$BUILD/$3" -dict="$ROOT/tests/fuzz/$2" \
            -max_total_time="$SECONDS_EACH" -rss_limit_mb=2048 -max_len="$4" -timeout=10 \
            -print_final_stats=1 -artifact_prefix="$BUILD/artifacts/$1-" >"$BUILD/$1.log" 2>&1 &
        local timer=$! fuzzer=""
        if [ -n "${CPU_SECONDS:-}" ]; then
            local tick used
            tick=$(getconf CLK_TCK)
            while kill -0 "$timer" 2>/dev/null; do
                sleep 5
                fuzzer=${fuzzer:-$(pgrep -P "$timer" -x "${1:0:15}" || true)}
                [ -n "$fuzzer" ] && [ -r "/proc/$fuzzer/stat" ] || continue
                used=$(awk -v t="$tick" '{ print int(($14 + $15) / t) }' "/proc/$fuzzer/stat")
                [ "$used" -ge "$CPU_SECONDS" ] && kill -INT "$fuzzer" && break
            done
        fi
        wait "$timer" || rc=$?
        echo "$1: exit $rc — $(grep -E '^#[0-9]+.*(DONE|pulse)' "$BUILD/$1.log" | tail -1)"
        grep -E 'stat::number_of_executed_units|stat::peak_rss_mb' "$BUILD/$1.log" || true
        tail -n1 "$BUILD/$1.cpu"
    fi
    if [ "${MERGE:-0}" = 1 ] && [ -d "$ROOT/tests/data/fuzz/$1" ]; then
        merge "$1"
    fi
}
one() {
    case "$1" in
        fuzz_bvh) run fuzz_bvh bvh.dict corpus-bvh "$MAXLEN" ;;
        fuzz_asf_amc) run fuzz_asf_amc asf_amc.dict corpus-asf-amc "$MAXLEN" ;;
        fuzz_c3d) run fuzz_c3d c3d.dict corpus-c3d "$MAXLEN" ;;
        fuzz_gltf) run fuzz_gltf gltf.dict corpus-gltf "$MAXLEN" ;;
        fuzz_fbx)  # the committed seeds (make_seeds.py: small binary and ASCII scenes)
            mkdir -p "$BUILD/corpus-fuzz_fbx"
            cp "$ROOT/tests/data/fuzz/fuzz_fbx"/* "$BUILD/corpus-fuzz_fbx/"
            run fuzz_fbx fbx.dict corpus-fuzz_fbx 16384
            ;;
        *)
            local dict="${1#fuzz_}.dict"
            mkdir -p "$BUILD/corpus-$1"
            cp "$ROOT/tests/data/fuzz/$1"/* "$BUILD/corpus-$1/"
            run "$1" "$dict" "corpus-$1" 4096
            ;;
    esac
}
if [ "${PARALLEL:-0}" = 1 ]; then  # two at a time: the next starts when one ends
    running=0
    for t in "${TARGETS[@]}"; do
        if [ "$running" -ge 2 ]; then
            wait -n || true
            running=$((running - 1))
        fi
        one "$t" &
        running=$((running + 1))
    done
    wait
else
    for t in "${TARGETS[@]}"; do
        one "$t"
    done
fi
ls "$BUILD/artifacts"
