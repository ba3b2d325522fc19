// The mean of the model's packings against the measurements (ensemble_check.h).
#include "ensemble_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "rng.h"

namespace dibble::loop {
EnsembleCheck ensemble_check(const Vec& d, const Vec& mean, const std::vector<std::string>& where, const NoiseModel& noise,
                             int packings, double alpha, int draws, uint64_t seed) {
  if (d.size() != noise.size() || mean.size() != noise.size() || where.size() != noise.size())
    throw std::invalid_argument("ensemble check: measured, model and noise model differ in size");
  if (packings < 1 || draws < 1) throw std::invalid_argument("ensemble check: needs at least one packing and one draw");
  EnsembleCheck c;
  c.packings = packings;
  const NoiseModel nm = noise.with_model_scaled(1.0 / std::sqrt(static_cast<double>(packings)));
  Vec r(d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    const bool ok = std::isfinite(d[i]) && std::isfinite(mean[i]);
    r[i] = ok ? d[i] - mean[i] : 0.0;  // NoiseModel: a non-finite entry counts as 0 too
    c.n += ok;
  }
  const Vec w = nm.whiten(r);
  for (double x : w) c.chi2 += x * x;
  c.groups = inference::group_misfit(w, where, alpha);
  const bool estimated = !nm.dof_model().empty() || !nm.dof_meas().empty();
  const std::vector<int> seg = inference::smoothing(where, nm).seg;  // the diagnosis' segments
  int exceed = 0;
  for (int b = 0; b < draws; ++b) {
    Rng rs(seed + 3 * uint64_t(b)), rm(seed + 3 * uint64_t(b) + 1), rn(seed + 3 * uint64_t(b) + 2);
    Vec e;
    if (estimated) {
      const Vec fn = inference::sd_factors(rs, nm.dof_model(), nm.sigma_model(), seg),
                fm = inference::sd_factors(rs, nm.dof_meas(), nm.sigma_meas(), seg);
      e = nm.draw_meas(rm, fm);
      const Vec n = nm.draw_model(rn, fn);
      for (size_t i = 0; i < e.size(); ++i) e[i] += n[i];
    } else {
      e = nm.draw_meas(rm);
      const Vec n = nm.draw_model(rn);
      for (size_t i = 0; i < e.size(); ++i) e[i] += n[i];
    }
    exceed += nm.chi2(e) >= c.chi2;
  }
  c.p = (1.0 + exceed) / (1.0 + draws);
  c.rejected = c.p < alpha;
  char b[400];
  std::snprintf(b, sizeof b,
                "chi2 = %.5g over %zu samples (chi2/n = %.4g), p = %.3g (simulated, %d draws; the packing scatter / sqrt(%d))",
                c.chi2, c.n, c.chi2 / static_cast<double>(std::max<size_t>(c.n, 1)), c.p, draws, packings);
  c.numbers = b;
  return c;
}

std::string packings_verdict(const std::string& verdict, const EnsembleCheck& c, double alpha) {
  char a[32];
  std::snprintf(a, sizeof a, "%g", alpha);
  const std::string mean = "the mean of the model's " + std::to_string(c.packings) + " packings";
  if (verdict.rfind("NOTHING MISSING", 0) != 0) return verdict;
  if (!c.rejected) return verdict + ". Checked by " + mean + ": " + c.numbers + ": what remains is noise at alpha = " + a;
  // Where the mean misses most: the groups by chi2, the first three.
  std::vector<const inference::GroupMisfit*> g;
  for (const auto& x : c.groups) g.push_back(&x);
  std::sort(g.begin(), g.end(), [](auto* x, auto* y) { return x->chi2 > y->chi2; });
  std::string where;
  for (size_t k = 0; k < g.size() && k < 3; ++k) {
    char w[200];
    std::snprintf(w, sizeof w, "%s%s (chi2 %.3g over %zu)", k ? ", " : "", g[k]->where.c_str(), g[k]->chi2, g[k]->n);
    where += w;
  }
  return "NOT CONFIRMED: one packing's misfit is within one run's packing scatter, but " + mean + " gives " + c.numbers +
         ", below alpha = " + a + ": the model misses the measurements beyond its packing scatter, most in " + where +
         ". The candidates were probed on one packing each, whose noise is one run's, and none stood out of it: which effect "
         "or parameter is missing is not decided here (probes with more packings, or a channel that scatters less, can). "
         "The diagnosis said: " + verdict;
}

std::string ensemble_check_text(const EnsembleCheck& c) {
  std::string s = "the model's mean over " + std::to_string(c.packings) + " packings against the measurements: " + c.numbers + "\n";
  for (const auto& g : c.groups) {
    char b[300];
    std::snprintf(b, sizeof b, "  %-50s chi2/n %8.3g over %5zu samples, p = %.3g\n", g.where.c_str(),
                  g.chi2 / static_cast<double>(std::max<size_t>(g.n, 1)), g.n, g.p);
    s += b;
  }
  return s;
}

}  // namespace dibble::loop
