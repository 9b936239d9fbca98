// Speed of the HP filter bank (METHOD.md "HP filter"): single solves at small and huge λ, the
// 144-solve speed bank and the 48-column position filter at N = 2000, 120 fps.
#include "core/signal/hp_filter.h"
#include "core/signal/scales.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

constexpr double kDt = 1.0 / 120.0;

std::vector<double> series(int n)
{
    std::mt19937 rng(1);
    std::normal_distribution<double> g;
    std::vector<double> y(n);
    double w = 0.0;
    for (int i = 0; i < n; ++i) {
        w += g(rng);
        y[i] = w + std::sin(i / 9.0);
    }
    return y;
}

void solveOne(benchmark::State& state, double fc)
{
    const std::vector<double> y = series(2000);
    const auto f = keypose::hpFactor(keypose::hpLambda(fc, kDt));
    std::vector<double> t(y.size());
    for (auto _ : state) {
        t = y;
        f->solve(t);
        benchmark::DoNotOptimize(t.data());
    }
}

void BM_SolveN2000_8Hz(benchmark::State& s) { solveOne(s, 8.0); }
void BM_SolveN2000_0p1Hz(benchmark::State& s) { solveOne(s, 0.1); }

std::vector<double> bankFrequencies()
{
    std::vector<double> fcs;
    for (double f : keypose::scaleList(8.0, 0.2, 0.95)) {
        fcs.push_back(f);
        fcs.push_back(f / 2.0);
    }
    return fcs;
}

void BM_Bank144_OneByOne(benchmark::State& state)
{
    const std::vector<double> v = series(2000);
    const std::vector<double> fcs = bankFrequencies();
    std::vector<double> t(v.size());
    for (auto _ : state) {
        for (double fc : fcs) {
            t = v;
            keypose::hpLowPass(t, fc, kDt);
            benchmark::DoNotOptimize(t.data());
        }
    }
}

void BM_Bank144_Interleaved(benchmark::State& state)
{
    const std::vector<double> v = series(2000);
    const std::vector<double> fcs = bankFrequencies();
    Eigen::MatrixXd out(2000, static_cast<int>(fcs.size()));
    for (auto _ : state) {
        keypose::hpLowPassBank(v, fcs, kDt, out);
        benchmark::DoNotOptimize(out.data());
    }
}

void BM_Positions48(benchmark::State& state)
{
    Eigen::MatrixXd x(2000, 48);
    for (int j = 0; j < 48; ++j) {
        const std::vector<double> y = series(2000);
        for (int i = 0; i < 2000; ++i)
            x(i, j) = y[i] * (j + 1);
    }
    Eigen::MatrixXd t = x;
    for (auto _ : state) {
        t = x;
        keypose::hpLowPassColumns(t, 10.0, kDt);
        benchmark::DoNotOptimize(t.data());
    }
}

BENCHMARK(BM_SolveN2000_8Hz)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveN2000_0p1Hz)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Bank144_OneByOne)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bank144_Interleaved)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Positions48)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
