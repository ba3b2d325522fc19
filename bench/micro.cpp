// Google Benchmark micro benchmarks: one solver step of the settled-bed case, and neighbour rebuild.
#include <benchmark/benchmark.h>

#include "scenario.h"

using namespace dibble;

static void BM_BedStep(benchmark::State& st) {
  app::Scenario sc = app::load_scenario("builtin:bench_bed");
  auto sim = app::build_simulation(sc, static_cast<int>(st.range(0)));
  dem::System& sys = sim->system();
  for (int k = 0; k < 2000; ++k) sys.step();  // let the bed form contacts
  for (auto _ : st) sys.step();
  st.counters["particle_steps/s"] =
      benchmark::Counter(double(sys.particles().size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_BedStep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_Rebuild(benchmark::State& st) {
  app::Scenario sc = app::load_scenario("builtin:bench_bed");
  auto sim = app::build_simulation(sc, 1);
  dem::System& sys = sim->system();
  for (int k = 0; k < 500; ++k) sys.step();
  for (auto _ : st) {
    sys.invalidate();
    sys.compute_forces();
  }
}
BENCHMARK(BM_Rebuild)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
