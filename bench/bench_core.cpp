// Engine benchmarks on the shared real clips: BVH parsing throughput and the analysis of a
// 2,000-frame 120 fps clip. Run through bench/run, which prints medians.
#include "core/formats/bvh.h"
#include "core/formats/clip_loader.h"
#include "core/keypose/alignment.h"
#include "core/keypose/extractor.h"
#include "core/keypose/directional.h"
#include "core/kinematics/batch_trig.h"
#include "core/kinematics/forward_kinematics.h"
#include "core/kinematics/joint_roles.h"
#include "core/kinematics/pose_features.h"

#include <cmath>

#include <benchmark/benchmark.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

std::filesystem::path mocapDir()
{
    if (const char* env = std::getenv("KEYPOSE_MOCAP_DIR"); env && *env)
        return env;
    return KEYPOSE_DEFAULT_MOCAP_DIR;
}

struct Text {
    std::string name;
    std::string bytes;
};

// The shared CMU BVH clips, read into memory once: parsing is measured, not the disk.
const std::vector<Text>& cmuClips()
{
    static const std::vector<Text> clips = [] {
        std::vector<Text> out;
        for (const auto& e : std::filesystem::directory_iterator(mocapDir() / "bvh")) {
            if (e.path().extension() != ".bvh")
                continue;
            std::ifstream in(e.path(), std::ios::binary);
            std::ostringstream s;
            s << in.rdbuf();
            out.push_back({e.path().filename().string(), s.str()});
        }
        return out;
    }();
    return clips;
}

void BM_ParseBvhCmu(benchmark::State& state)
{
    const auto& clips = cmuClips();
    if (clips.empty()) {
        state.SkipWithError("no clips in KEYPOSE_MOCAP_DIR/bvh");
        return;
    }
    size_t bytes = 0;
    for (auto _ : state) {
        for (const Text& t : clips) {
            keypose::Clip clip = keypose::parseBvh(t.bytes, t.name);
            benchmark::DoNotOptimize(clip.motion.values.data());
            bytes += t.bytes.size();
        }
    }
    state.SetBytesProcessed(static_cast<int64_t>(bytes));
}
BENCHMARK(BM_ParseBvhCmu)->Unit(benchmark::kMillisecond);

void BM_LoadBvhFile(benchmark::State& state)
{
    const auto path = mocapDir() / "bvh" / "13_10.bvh";
    const auto size = std::filesystem::file_size(path);
    for (auto _ : state) {
        keypose::Clip clip = keypose::loadBvh(path.string());
        benchmark::DoNotOptimize(clip.motion.values.data());
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * size));
}
BENCHMARK(BM_LoadBvhFile)->Unit(benchmark::kMillisecond);

// A 2,000-frame 120 fps clip: frames 1–2000 of 13_10.bvh (2,397 frames, its T-pose dropped).
const keypose::Clip& clip2000()
{
    static const keypose::Clip clip = [] {
        keypose::Clip c = keypose::loadClip((mocapDir() / "bvh" / "13_10.bvh").string());
        c.motion.values = c.motion.values.middleRows(1, 2000).eval();
        return c;
    }();
    return clip;
}

void reportStages(benchmark::State& state, const keypose::Analysis& a)
{
    state.counters["kinematics_ms"] = a.timings.kinematics;
    state.counters["filter_ms"] = a.timings.filter;
    state.counters["matching_ms"] = a.timings.matching;
    state.counters["clustering_ms"] = a.timings.clustering;
}

// The whole analysis after loading: FK, position filter, speed, 144-solve bank, DP, Ward+Mojena.
void BM_Analyze2000Frames(benchmark::State& state)
{
    const keypose::Clip& clip = clip2000();
    keypose::Params p;
    p.leadIn = 0;
    p.leadOut = 0;
    keypose::Analysis last;
    for (auto _ : state) {
        last = keypose::analyze(clip, p);
        benchmark::DoNotOptimize(last.keyposes.data());
    }
    reportStages(state, last);
}
BENCHMARK(BM_Analyze2000Frames)->Unit(benchmark::kMillisecond);

// Two 2,000-frame clips aligned on their keyposes (issue 19, target <= 10 ms): the keyposes'
// descriptors (FK of those frames) and the DP, both ways mirrored; the analyses are done before
// (a library has them cached). The second clip: 2,000 frames of another subject's take (94_01).
void BM_AlignTwo2000FrameClips(benchmark::State& state)
{
    const keypose::Clip& a = clip2000();
    static const keypose::Clip b = [] {
        keypose::Clip c = keypose::loadClip((mocapDir() / "bvh" / "94_01.bvh").string());
        c.motion.values = c.motion.values.middleRows(1, 2000).eval();
        return c;
    }();
    const keypose::Analysis aa = keypose::analyze(a, keypose::Params {});
    const keypose::Analysis ab = keypose::analyze(b, keypose::Params {});
    keypose::AlignOptions options;
    options.mirror = true;
    for (auto _ : state) {
        const keypose::Alignment al = keypose::alignClips(
            { keypose::alignedClip(a, aa.roles, aa.keyposes),
                keypose::alignedClip(b, ab.roles, ab.keyposes) },
            options);
        benchmark::DoNotOptimize(al.rows.data());
    }
    state.counters["keyposes"] = double(aa.keyposes.size() + ab.keyposes.size());
}
BENCHMARK(BM_AlignTwo2000FrameClips)->Unit(benchmark::kMillisecond);

// Step 1 alone on the same clip (the analysis' `kinematics_ms`): the principal-joint series.
void BM_PrincipalSeries2000Frames(benchmark::State& state)
{
    const keypose::Clip& clip = clip2000();
    const keypose::RoleMap roles = keypose::findRoles(clip.skeleton);
    const double height = keypose::restBodyHeight(clip.skeleton, roles);
    for (auto _ : state) {
        Eigen::MatrixXd x = keypose::principalJointSeries(clip, roles, 0, 1999, height);
        benchmark::DoNotOptimize(x.data());
    }
}
BENCHMARK(BM_PrincipalSeries2000Frames)->Unit(benchmark::kMillisecond);

// The same series by the views' per-frame path (computePose with std::sin / std::cos on the whole
// skeleton): what the reduced skeleton and the batched sin / cos (kinematics/batch_trig.h) save.
void BM_PrincipalSeriesPerFrame2000Frames(benchmark::State& state)
{
    const keypose::Clip& clip = clip2000();
    const keypose::RoleMap roles = keypose::findRoles(clip.skeleton);
    keypose::Pose pose;
    Eigen::MatrixXd x(2000, 3 * static_cast<int>(roles.featureJoints.size()));
    for (auto _ : state) {
        for (int f = 0; f < 2000; ++f) {
            keypose::computePose(clip.skeleton, clip.motion.values.row(f).data(), pose);
            const Eigen::Matrix3d rt = pose.rotations[roles.pelvis].transpose();
            for (std::size_t r = 0; r < roles.featureJoints.size(); ++r)
                x.row(f).segment<3>(3 * static_cast<int>(r)) =
                    (rt * (pose.positions[roles.featureJoints[r]] - pose.positions[roles.pelvis]))
                        .transpose();
        }
        benchmark::DoNotOptimize(x.data());
    }
}
BENCHMARK(BM_PrincipalSeriesPerFrame2000Frames)->Unit(benchmark::kMillisecond);

// sin and cos of every value of the clip (2,000 × its channels): libmvec vs std::sin / std::cos.
void sinCosBench(benchmark::State& state, bool batch)
{
    const keypose::Clip& clip = clip2000();
    std::vector<float> deg(clip.motion.values.data(),
                           clip.motion.values.data() + clip.motion.values.size());
    std::vector<double> s(deg.size()), c(deg.size());
    for (auto _ : state) {
        if (batch) {
            keypose::sinCosDegrees(deg.data(), deg.size(), s.data(), c.data());
        } else {
            for (std::size_t i = 0; i < deg.size(); ++i) {
                const double a = deg[i] * (3.14159265358979323846 / 180.0);
                s[i] = std::sin(a);
                c[i] = std::cos(a);
            }
        }
        benchmark::DoNotOptimize(s.data());
        benchmark::DoNotOptimize(c.data());
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * deg.size()));
}
void BM_SinCosBatch(benchmark::State& state) { sinCosBench(state, true); }
void BM_SinCosStd(benchmark::State& state) { sinCosBench(state, false); }
BENCHMARK(BM_SinCosBatch)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SinCosStd)->Unit(benchmark::kMillisecond);

// The same with lead-in/out detection on (the default), which runs FK on 2 × 600 more frames.
void BM_Analyze2000FramesDefault(benchmark::State& state)
{
    const keypose::Clip& clip = clip2000();
    for (auto _ : state) {
        keypose::Analysis a = keypose::analyze(clip);
        benchmark::DoNotOptimize(a.keyposes.data());
    }
}
BENCHMARK(BM_Analyze2000FramesDefault)->Unit(benchmark::kMillisecond);

// The adaptive-directional variant on the same clip, after its analysis (docs/method.md, "The
// directional variant"): the pose curve again, the bank, the speed that turned at 72 windows.
void BM_Directional2000Frames(benchmark::State& state)
{
    const keypose::Clip& clip = clip2000();
    keypose::Params p;
    p.leadIn = 0;
    p.leadOut = 0;
    const keypose::Analysis a = keypose::analyze(clip, p);
    for (auto _ : state) {
        keypose::DirectionalResult d = keypose::directionalKeyposes(clip, a);
        benchmark::DoNotOptimize(d.keyposes.data());
    }
}
BENCHMARK(BM_Directional2000Frames)->Unit(benchmark::kMillisecond);

// The same clip declared at 10,000 fps (the fastest frame time readers accept): the HP factors
// converge slowly there and must stay bounded by the clip's length (docs/method.md, HP filter).
void BM_Analyze2000FramesAt10kHz(benchmark::State& state)
{
    const keypose::Clip& clip = clip2000();
    keypose::Params p;
    p.fps = 10000;
    for (auto _ : state) {
        keypose::Analysis a = keypose::analyze(clip, p);
        benchmark::DoNotOptimize(a.keyposes.data());
    }
}
BENCHMARK(BM_Analyze2000FramesAt10kHz)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
