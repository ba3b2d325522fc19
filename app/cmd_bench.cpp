// `dibble bench`: the settled-bed case, timed after a warm-up, reported as particle-steps per second
// with the final bed height and kinetic energy (to check the physics against the peer code).
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "simd_variants.h"
#include "scenario.h"

namespace dibble::app {

int cmd_bench(const BenchOptions& o) {
  Scenario sc = load_scenario(o.scenario, o.overrides);
  auto sim = build_simulation(sc, o.threads);
  dem::System& sys = sim->system();
  sys.prepare();
  for (long k = 0; k < o.warmup; ++k) sys.step();
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < o.steps; ++k) sys.step();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double top = 0;
  for (size_t i = 0; i < sys.particles().size(); ++i)
    top = std::max(top, sys.particles().x[i].z() + sys.particles().r[i]);
  const double n = double(sys.particles().size());
  // (Which vector variant ran: all give the same bits, not the same speed; core/simd_variants.h.)
  std::printf("dibble bench: %s, %d thread(s), lanes %s\n", sc.name.c_str(), o.threads, simd_name(simd_variant));
  std::printf("particles %zu  warm-up %ld  measured steps %ld  wall %.3f s\n", sys.particles().size(), o.warmup,
              o.steps, wall);
  std::printf("particle-steps/s %.4g  (per thread %.4g)\n", n * o.steps / wall, n * o.steps / wall / o.threads);
  std::printf("final t %.6g s  bed top %.6g m  kinetic energy %.6g J  coordination %.4g  rebuilds %ld\n", sys.time(),
              top, sys.kinetic_energy(), sys.coordination_number(), sys.rebuilds());
  // Memory: the process's peak resident set (getrusage; includes the binary and libraries, about
  // 20 MB) and what the per-pair and per-bond records hold, so that bytes per particle and per
  // contact can be read off (bench/scaling.sh).
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const dem::NeighborList& nl = sys.neighbors();
  const size_t pairs = nl.pairs();
  // Per listed pair: partner slot, partner id (kept for the history carry-over at the next build),
  // touching flag, contact history.
  const double hist_per_pair = pairs ? 8.0 * nl.hist.size() / pairs : 0.0;
  std::printf("memory: peak RSS %.1f MiB (%.0f B per particle); neighbour list %zu pairs, %zu touching, "
              "%.0f B per pair (slot 4, partner id 8, flag 1, history %.0f), %.3g pairs per touching contact\n",
              ru.ru_maxrss / 1024.0, ru.ru_maxrss * 1024.0 / n, pairs, nl.touching(), 13.0 + hist_per_pair,
              hist_per_pair, nl.touching() ? double(pairs) / nl.touching() : 0.0);
  if (sys.model().has_bonds())
    std::printf("bonds %zu intact (%.3g per particle), %ld broken\n", sys.bonds().size(), sys.bonds().size() / n,
                sys.bonds().broken());
  return 0;
}

}  // namespace dibble::app
