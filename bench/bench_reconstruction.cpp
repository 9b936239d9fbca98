// Reconstruction error (issue 18) on a 2,000-frame 120 fps clip, as the clip view recomputes it
// on each keypose edit: the per-frame curve from a precomputed base (the original positions, kept
// per clip: only the rebuilt frames need forward kinematics), the same with the original's
// forward kinematics done each time, and the base alone. Target: the curve ≤ 30 ms.
// Run through bench/run, which prints medians.
#include "core/evaluation/reconstruction.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/extractor.h"

#include <benchmark/benchmark.h>
#include <cstdlib>
#include <filesystem>

namespace {

std::filesystem::path mocapDir()
{
    if (const char* env = std::getenv("KEYPOSE_MOCAP_DIR"); env && *env)
        return env;
    return KEYPOSE_DEFAULT_MOCAP_DIR;
}

// Frames 1–2000 of 13_10.bvh (as bench_core's BM_Analyze2000Frames), analysed without lead-in.
struct Input {
    keypose::Clip clip;
    keypose::Analysis analysis;
    keypose::ReconstructionSpan span;
    keypose::ReconstructionBase base;
};
const Input& input()
{
    static const Input in = [] {
        Input i;
        i.clip = keypose::loadClip((mocapDir() / "bvh" / "13_10.bvh").string());
        i.clip.motion.values = i.clip.motion.values.middleRows(1, 2000).eval();
        keypose::Params p;
        p.leadIn = 0;
        p.leadOut = 0;
        i.analysis = keypose::analyze(i.clip, p);
        i.span = keypose::reconstructionSpan(i.analysis);
        i.base = keypose::reconstructionBase(i.clip, i.span);
        return i;
    }();
    return in;
}

void BM_ReconstructionCurve2000Frames(benchmark::State& state)
{
    const Input& in = input();
    const bool withBase = state.range(0) != 0;
    for (auto _ : state) {
        const keypose::Reconstruction r = keypose::reconstruct(
            in.clip, in.span, in.analysis.keyposes, withBase ? &in.base : nullptr);
        benchmark::DoNotOptimize(r.curve.data());
    }
    state.counters["keyposes"] = double(in.analysis.keyposes.size());
    state.counters["joints"] = double(in.clip.skeleton.jointCount());
}
BENCHMARK(BM_ReconstructionCurve2000Frames)
    ->ArgName("base")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);

void BM_ReconstructionBase2000Frames(benchmark::State& state)
{
    const Input& in = input();
    for (auto _ : state) {
        const keypose::ReconstructionBase b = keypose::reconstructionBase(in.clip, in.span);
        benchmark::DoNotOptimize(b.positions.data());
    }
}
BENCHMARK(BM_ReconstructionBase2000Frames)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
