// Finding the joint roles of a 200-joint skeleton (target ≤ 1 ms): a real rig (CMU 07_01, Daz
// layout with fingers) grown to 200 joints by a face rig under the head, with its own names and
// with meaningless names (structure alone), and a 200-joint tree that is not a body (generic).
#include "core/formats/clip_loader.h"
#include "core/kinematics/joint_roles.h"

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

keypose::Skeleton rig200(bool meaningless)
{
    keypose::Skeleton s = keypose::loadClip((mocapDir() / "bvh" / "07_01.bvh").string()).skeleton;
    const int head = s.find("head");
    for (int k = 0; s.jointCount() < 200; ++k) {  // face joints: short chains of three
        int j = s.addJoint("face" + std::to_string(k), head, {0.3 * (k % 7 - 3), 2.0, 1.0}, {});
        j = s.addJoint("face" + std::to_string(k) + "b", j, {0.2, 0.1, 0.3}, {});
        s.addJoint("face" + std::to_string(k) + "c", j, {0.1, 0.1, 0.2}, {}, true);
    }
    if (meaningless)
        for (int j = 0; j < s.jointCount(); ++j)
            s.names[j] = "j" + std::to_string(j);
    return s;
}

keypose::Skeleton tree200()
{
    keypose::Skeleton s;
    s.addJoint("root", -1, {0, 0, 0}, {});
    for (int j = 1; j < 200; ++j)
        s.addJoint("n" + std::to_string(j), (j * 7919) % j, {1.0 + j % 3, 0.5 * (j % 5), 0.2}, {});
    return s;
}

void run(benchmark::State& state, const keypose::Skeleton& s)
{
    for (auto _ : state)
        benchmark::DoNotOptimize(keypose::findRoles(s));
    state.counters["joints"] = s.jointCount();
}

void BM_RolesRig200Named(benchmark::State& state) { run(state, rig200(false)); }
void BM_RolesRig200Meaningless(benchmark::State& state) { run(state, rig200(true)); }
void BM_RolesGeneric200(benchmark::State& state) { run(state, tree200()); }

BENCHMARK(BM_RolesRig200Named)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RolesRig200Meaningless)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RolesGeneric200)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
