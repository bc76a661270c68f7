// make bench: engine step cost per bond (ns per bond-step), steps per second, memory per bond + sphere, the
// step's memory traffic against a STREAM-like triad (roofline), for the reference kernel and the fast one in
// the same run (engine/core/bond_kernel.hpp), and the cost's growth with size (10^4 to 10^6 bonds).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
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
        {"dogbone_1layer_elastoplastic",
         "tensile",
         {{"shape", "astm-d6693-iv"}, {"layers", 1}},
         "elastoplastic"},
        {"disc_1layer_rotations",
         "puncture",
         {{"shape", "astm-d4833-disc"}, {"layers", 1}},
         "cohesive-brittle",
         true},
        {"dogbone_1layer_rotations",
         "tensile",
         {{"shape", "astm-d6693-iv"}, {"layers", 1}},
         "cohesive-brittle",
         true},
        {"disc_1layer_moments",
         "puncture",
         {{"shape", "astm-d4833-disc"}, {"layers", 1}},
         "cohesive-brittle",
         true,
         true},
    };
    return c;
}

// Benchmark argument -> kernel: 0 reference (the original scalar loop), 1 scalar (slot layout), 2 simd.
BondKernel kernel_arg(std::int64_t k) {
    return k == 0 ? BondKernel::Reference : k == 1 ? BondKernel::Scalar : BondKernel::Simd;
}

// Steps the simulation once per benchmark iteration, keeping each step's wall time: on a shared machine the
// fastest steps (10th percentile) are the ones no other process interrupted.
std::vector<double> timed_steps(benchmark::State& state, Simulation& sim) {
    std::vector<double> seconds;
    for (auto _ : state) {
        const auto t0 = std::chrono::steady_clock::now();
        sim.step();
        seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return seconds;
}

void report(benchmark::State& state, const bench::Prepared& p, int threads,
            std::vector<double> step_seconds) {
    const double bonds = static_cast<double>(p.spec.bonds());
    const double iters = static_cast<double>(state.iterations());
    state.SetLabel(p.sim->kernel_name());
    state.counters["bonds"] = bonds;
    state.counters["particles"] = static_cast<double>(p.spec.size());
    state.counters["threads"] = threads;
    state.counters["ns_per_bond_step"] =
        benchmark::Counter(bonds * iters * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["steps_per_s"] = benchmark::Counter(iters, benchmark::Counter::kIsRate);
    state.counters["bytes_per_bond_plus_sphere"] =
        static_cast<double>(p.sim->memory_bytes()) / (bonds + static_cast<double>(p.spec.size()));
    // Roofline: the step's compulsory traffic (BondedModel::step_traffic_bytes) per bond and as a bandwidth.
    const double traffic = static_cast<double>(p.sim->step_traffic_bytes());
    state.counters["traffic_bytes_per_bond_step"] = traffic / bonds;
    state.counters["GB_per_s"] = benchmark::Counter(traffic * iters * 1e-9, benchmark::Counter::kIsRate);
    // The adaptive balance of the threads (engine/core/thread_balance.hpp): thread 0's share of the pass at
    // the end, and how often the shares moved during the timed steps and the warm-up.
    if (const std::vector<double> shares = p.sim->thread_shares(); shares.size() > 1) {
        state.counters["thread0_share"] = shares[0];
        state.counters["rebalances"] = static_cast<double>(p.sim->thread_rebalances());
    }
    if (!step_seconds.empty()) {
        std::sort(step_seconds.begin(), step_seconds.end());
        auto at = [&](double q) {
            return step_seconds[static_cast<std::size_t>(q * static_cast<double>(step_seconds.size() - 1))];
        };
        state.counters["p10_ns_per_bond_step"] = at(0.1) * 1e9 / bonds;
        state.counters["p50_ns_per_bond_step"] = at(0.5) * 1e9 / bonds;
    }
}

void BM_Step(benchmark::State& state) {
    const auto& c = cases().at(static_cast<std::size_t>(state.range(0)));
    const int threads = static_cast<int>(state.range(1));
    auto p = bench::prepare(c, threads, kernel_arg(state.range(2)));
    for (int i = 0; i < 20; ++i) p.sim->step();  // warm caches, load the bonds
    report(state, p, threads, timed_steps(state, *p.sim));
    state.SetLabel(c.name + " " + p.sim->kernel_name());
}

// Cost growth with size: square sheets of 1 or 6 layers from ~10^4 to ~10^6 bonds.
void BM_StepScaling(benchmark::State& state) {
    const double side_mm = static_cast<double>(state.range(0));
    const int layers = static_cast<int>(state.range(1));
    const int threads = static_cast<int>(state.range(2));
    bench::BenchCase c{"sheet",
                       "tensile",
                       {{"shape", "rectangle"},
                        {"width_mm", side_mm},
                        {"length_mm", side_mm},
                        {"grip_length_mm", 1},
                        {"layers", layers}}};
    auto p = bench::prepare(c, threads, kernel_arg(state.range(3)));
    for (int i = 0; i < 10; ++i) p.sim->step();
    report(state, p, threads, timed_steps(state, *p.sim));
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
    state.counters["GB_per_s"] = benchmark::Counter(
        3.0 * 8.0 * static_cast<double>(n) * static_cast<double>(state.iterations()) * 1e-9,
        benchmark::Counter::kIsRate);
    state.counters["threads"] = threads;
}

}  // namespace

// Args: case, threads, kernel (0 reference, 1 scalar slot kernel, 2 simd).
BENCHMARK(BM_Step)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5, 6, 7}, {1, 2}, {0, 2}})
    ->ArgsProduct({{0, 1, 5, 6}, {1}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);
// Args: side [mm], layers, threads, kernel: 1 layer 16 .. 162 mm and 6 layers 7 .. 66 mm are ~10^4 .. 10^6
// bonds.
BENCHMARK(BM_StepScaling)
    ->ArgsProduct({{16, 24, 36, 52, 76, 110, 162}, {1}, {1, 2}, {0, 2}})
    ->ArgsProduct({{7, 10, 15, 21, 31, 45, 66}, {6}, {1, 2}, {0, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(0.5);
BENCHMARK(BM_Triad)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
