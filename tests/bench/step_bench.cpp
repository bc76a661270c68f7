// make bench: engine step cost per bond (ns per bond-step), steps per second, memory per bond + sphere, and a
// STREAM-like triad so the kernels can be placed against the machine's memory bandwidth.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <vector>

#include "step_timing.hpp"

using namespace gmdem;

namespace {

const std::vector<bench::BenchCase>& cases() {
    static const std::vector<bench::BenchCase> c = {
        {"disc_1layer", "puncture", {{"shape", "astm-d4833-disc"}, {"layers", 1}}},
        {"disc_6layer", "puncture", {{"shape", "astm-d4833-disc"}, {"layers", 6}}},
        {"dogbone_1layer", "tensile", {{"shape", "astm-d6693-iv"}, {"layers", 1}}},
        {"paper_block_1layer", "tensile", {{"shape", "paper-block-d6693"}, {"layers", 1}}},
    };
    return c;
}

void BM_Step(benchmark::State& state) {
    const auto& c = cases().at(static_cast<std::size_t>(state.range(0)));
    const int threads = static_cast<int>(state.range(1));
    auto p = bench::prepare(c, threads);
    for (int i = 0; i < 20; ++i) p.sim->step();  // warm caches, load the bonds
    for (auto _ : state) p.sim->step();
    const double bonds = static_cast<double>(p.spec.bonds());
    state.SetLabel(c.name);
    state.counters["bonds"] = bonds;
    state.counters["particles"] = static_cast<double>(p.spec.size());
    state.counters["threads"] = threads;
    state.counters["ns_per_bond_step"] =
        benchmark::Counter(bonds * static_cast<double>(state.iterations()) * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["bytes_per_bond_plus_sphere"] =
        static_cast<double>(p.sim->memory_bytes()) / (bonds + static_cast<double>(p.spec.size()));
}

// Cost growth with size: square 1-layer sheets from ~10^4 to ~10^6 bonds.
void BM_StepScaling(benchmark::State& state) {
    const double side_mm = static_cast<double>(state.range(0));
    const int threads = static_cast<int>(state.range(1));
    bench::BenchCase c{"sheet", "tensile",
                       {{"shape", "rectangle"}, {"width_mm", side_mm}, {"length_mm", side_mm}, {"grip_length_mm", 1}}};
    auto p = bench::prepare(c, threads);
    for (int i = 0; i < 10; ++i) p.sim->step();
    for (auto _ : state) p.sim->step();
    const double bonds = static_cast<double>(p.spec.bonds());
    state.counters["bonds"] = bonds;
    state.counters["threads"] = threads;
    state.counters["ns_per_bond_step"] =
        benchmark::Counter(bonds * static_cast<double>(state.iterations()) * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["bytes_per_bond_plus_sphere"] =
        static_cast<double>(p.sim->memory_bytes()) / (bonds + static_cast<double>(p.spec.size()));
}

// STREAM triad a = b + s c on arrays far larger than the caches: the machine's sustainable bandwidth.
void BM_Triad(benchmark::State& state) {
    const std::size_t n = 16u << 20;  // 3 x 128 MiB
    const int threads = static_cast<int>(state.range(0));
    std::vector<double> a(n, 0), b(n, 1), c(n, 2);
    const double s = 3;
    for (auto _ : state) {
#pragma omp parallel for num_threads(threads) schedule(static)
        for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
        benchmark::DoNotOptimize(a.data());
    }
    state.counters["GB_per_s"] = benchmark::Counter(3.0 * 8.0 * static_cast<double>(n) * static_cast<double>(state.iterations()) * 1e-9,
                                                    benchmark::Counter::kIsRate);
    state.counters["threads"] = threads;
}

}  // namespace

BENCHMARK(BM_Step)->ArgsProduct({{0, 1, 2, 3}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_StepScaling)->ArgsProduct({{6, 18, 54, 108}, {2}})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_Triad)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
