// The library (owner: libcore): pose search over every keypose and listing the clips, on an
// indexed library given by KEYPOSE_BENCH_LIBRARY (bench/run makes one with make_library.py).
#include "core/library/library.h"

#include <benchmark/benchmark.h>
#include <cstdio>
#include <cstdlib>

namespace {

using keypose::library::Library;

const char* libraryDir()
{
    const char* dir = std::getenv("KEYPOSE_BENCH_LIBRARY");
    if (!dir || !*dir) {
        std::fprintf(stderr, "set KEYPOSE_BENCH_LIBRARY to an indexed library folder\n");
        std::exit(2);
    }
    return dir;
}

// The first clip with a keypose: the query.
std::pair<std::int64_t, int> query(const Library& lib, int& keyposes)
{
    std::pair<std::int64_t, int> q { 0, -1 };
    keyposes = 0;
    for (const auto& row : lib.clips()) {
        keyposes += static_cast<int>(row.keyposes.size());
        if (q.second < 0 && !row.keyposes.empty())
            q = { row.id, row.keyposes.front() };
    }
    return q;
}

// "Find similar poses" as the window runs it again and again: descriptors already in memory.
void BM_SimilarWarm(benchmark::State& state)
{
    auto lib = Library::open(libraryDir());
    int keyposes = 0;
    const auto [clip, frame] = query(*lib, keyposes);
    lib->poses().similar(clip, frame, 50, state.range(0) != 0);
    for (auto _ : state)
        benchmark::DoNotOptimize(lib->poses().similar(clip, frame, 50, state.range(0) != 0));
    state.counters["keyposes"] = keyposes;
}
BENCHMARK(BM_SimilarWarm)->Arg(0)->Arg(1)->ArgName("mirror")->Unit(benchmark::kMillisecond);

// The first search after opening: loads every descriptor from cache.db.
void BM_SimilarCold(benchmark::State& state)
{
    for (auto _ : state) {
        state.PauseTiming();
        auto lib = Library::open(libraryDir());
        int keyposes = 0;
        const auto [clip, frame] = query(*lib, keyposes);
        state.ResumeTiming();
        benchmark::DoNotOptimize(lib->poses().similar(clip, frame, 50, true));
    }
}
BENCHMARK(BM_SimilarCold)->Unit(benchmark::kMillisecond)->Iterations(5);

// Every clip row with its keyposes after edits (what the library window lists).
void BM_Clips(benchmark::State& state)
{
    auto lib = Library::open(libraryDir());
    for (auto _ : state)
        benchmark::DoNotOptimize(lib->clips());
}
BENCHMARK(BM_Clips)->Unit(benchmark::kMillisecond);

// Opening: both databases checked (library.db quick_check, cache.db version and size).
void BM_Open(benchmark::State& state)
{
    for (auto _ : state)
        benchmark::DoNotOptimize(Library::open(libraryDir()));
}
BENCHMARK(BM_Open)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
