#include "inference.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "misfit.h"

namespace dibble::loop::inference {
namespace {

// --- a candidate's quadratic model ------------------------------------------------------------

struct Geom {
  double z1 = 0, z2 = 0;    // the probes' displacements from the base (distinct, non-zero)
  double zlo = 0, zhi = 0;  // the searched displacements (zlo <= 0 <= zhi)
};
// Lagrange basis through z = 0, z1, z2 (the baseline's weight drops out: q(z) = L1 s1 + L2 s2).
double lag1(const Geom& g, double z) { return z * (z - g.z2) / (g.z1 * (g.z1 - g.z2)); }
double lag2(const Geom& g, double z) { return z * (z - g.z1) / (g.z2 * (g.z2 - g.z1)); }

struct Basis {  // one candidate's whitened signatures (observed, or re-drawn in a simulation)
  const Vec* h;
  const Vec* f;
  Geom g;
};

double dot(const Vec& a, const Vec& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

void add_q(Vec& out, const Basis& b, double z, double sign = 1) {
  const double a1 = sign * lag1(b.g, z), a2 = sign * lag2(b.g, z);
  if (a1 == 0 && a2 == 0) return;
  for (size_t i = 0; i < out.size(); ++i) out[i] += a1 * (*b.h)[i] + a2 * (*b.f)[i];
}

struct Fit1 {
  double z = 0, chi2 = 0;
};
// chi2(z) = |u - L1 h - L2 f|^2 is a quartic in z: six dot products, then the global minimum on
// [zlo, zhi] from a grid refined by golden section. Ties keep z = 0 (no evidence, no effect).
Fit1 fit1(const Vec& u, const Basis& b) {
  const double uu = dot(u, u), uh = dot(u, *b.h), uf = dot(u, *b.f), hh = dot(*b.h, *b.h), hf = dot(*b.h, *b.f),
               ff = dot(*b.f, *b.f);
  auto chi = [&](double z) {
    const double a = lag1(b.g, z), c = lag2(b.g, z);
    return uu - 2 * (a * uh + c * uf) + a * a * hh + 2 * a * c * hf + c * c * ff;
  };
  Fit1 best{0.0, uu};
  constexpr int kGrid = 160;
  const double step = (b.g.zhi - b.g.zlo) / kGrid;
  for (int i = 0; i <= kGrid; ++i) {
    const double z = b.g.zlo + step * i, c = chi(z);
    if (c < best.chi2 - 1e-12 * (1 + std::fabs(best.chi2))) best = {z, c};
  }
  double lo = std::max(b.g.zlo, best.z - step), hi = std::min(b.g.zhi, best.z + step);
  const double gr = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo), f1 = chi(x1), f2 = chi(x2);
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2) hi = x2, x2 = x1, f2 = f1, x1 = hi - gr * (hi - lo), f1 = chi(x1);
    else lo = x1, x1 = x2, f1 = f2, x2 = lo + gr * (hi - lo), f2 = chi(x2);
  }
  const double z = 0.5 * (lo + hi), c = chi(z);
  if (c < best.chi2) best = {z, c};
  return best;
}

struct FitN {
  Vec z;
  double chi2 = 0;
};
// Several candidates at once (additive): coordinate descent, each coordinate a global 1-D fit.
FitN fitn(const Vec& u, const std::vector<Basis>& bs, Vec z) {
  z.resize(bs.size(), 0.0);
  Vec r = u;
  for (size_t k = 0; k < bs.size(); ++k) add_q(r, bs[k], z[k], -1);
  for (int sweep = 0; sweep < 12; ++sweep) {
    double change = 0;
    for (size_t k = 0; k < bs.size(); ++k) {
      add_q(r, bs[k], z[k], +1);
      const Fit1 f = fit1(r, bs[k]);
      change = std::max(change, std::fabs(f.z - z[k]) / (bs[k].g.zhi - bs[k].g.zlo));
      z[k] = f.z;
      add_q(r, bs[k], z[k], -1);
    }
    if (bs.size() == 1 || change < 1e-7) break;
  }
  return {z, dot(r, r)};
}

}  // namespace

// --- smoothing and draws ---------------------------------------------------------------------

// The signature smoothed within each experiment/channel/phase segment (seg: a segment number per
// sample) by local linear regression over 2 w + 1 samples (a Savitzky-Golay filter of order 1;
// Savitzky & Golay 1964): inside a segment the centred moving average, at its ends a one-sided
// window that keeps the signature's slope (a plain average there would flatten a peak at a
// phase boundary, which is where the penetration force peaks). The half-width is per sample
// (w[i]): 0 where the model has little packing noise to remove (a planter in air), so that a
// sharp signature (a Coulomb friction's jump when a jaw reverses) is kept as it is.
Vec smoothed(const Vec& x, const std::vector<int>& seg, const std::vector<int>& w) {
  Vec out(x.size(), 0.0);
  for (size_t i = 0; i < x.size(); ++i) {
    double s0 = 0, s1 = 0, s2 = 0, y0 = 0, y1 = 0;
    for (long j = static_cast<long>(i) - w[i]; j <= static_cast<long>(i) + w[i]; ++j)
      if (j >= 0 && j < static_cast<long>(x.size()) && seg[j] == seg[i] && std::isfinite(x[j])) {
        const double u = static_cast<double>(j - static_cast<long>(i));
        s0 += 1, s1 += u, s2 += u * u, y0 += x[j], y1 += u * x[j];
      }
    const double det = s0 * s2 - s1 * s1;
    out[i] = s0 == 0 ? 0.0 : det > 1e-9 ? (s2 * y0 - s1 * y1) / det : y0 / s0;  // the fitted line at u = 0
  }
  return out;
}

Smoothing smoothing(const std::vector<std::string>& where, const NoiseModel& noise, int half_width) {
  const size_t n = where.size();
  Smoothing sm{std::vector<int>(n, 0), std::vector<int>(n, half_width)};
  for (size_t i = 1; i < n; ++i) sm.seg[i] = sm.seg[i - 1] + (where[i] != where[i - 1]);
  // Smooth where the model's packing noise is at least a tenth of the sample's variance.
  for (size_t i = 0; i < n; ++i) {
    const double sn = noise.sigma_model()[i], total = sn * sn + std::pow(noise.sigma_meas()[i], 2) + std::pow(noise.sigma_white()[i], 2);
    if (!(sn * sn > 0.1 * total)) sm.width[i] = 0;
  }
  return sm;
}

Vec sd_factors(Rng& r, const Vec& dof, const Vec& sigma, const std::vector<int>& seg) {
  Vec f(seg.size(), 1.0);
  if (dof.empty()) return f;
  for (size_t i = 0; i < seg.size();) {
    size_t j = i;
    double inv = 0;
    int k = 0;
    for (; j < seg.size() && seg[j] == seg[i]; ++j)
      if (sigma[j] > 0 && std::isfinite(dof[j])) inv += 1 / dof[j], ++k;
    const double nu = k ? k / inv : 0, x = k ? std::sqrt(nu / chi_square(r, nu)) : 1.0;
    for (; i < j; ++i) f[i] = x;
  }
  return f;
}

namespace {

Vec minus(const Vec& a, const Vec& b) {
  Vec o(a.size());
  for (size_t i = 0; i < a.size(); ++i) o[i] = std::isfinite(a[i]) && std::isfinite(b[i]) ? a[i] - b[i] : 0.0;
  return o;
}

uint64_t mix(uint64_t seed, uint64_t draw, uint64_t slot) {
  Rng r(seed ^ (0x9E3779B97F4A7C15ull * (draw + 1)) ^ (0xC2B2AE3D27D4EB4Full * (slot + 1)));
  return r.next();
}

struct Cand {
  CandidateSpec spec;
  Geom g;
  Vec s1, s2;  // smoothed signatures of the probes (model minus baseline)
  Vec h, f;    // whitened
  int widenings = 0, refinements = 0;
  Basis basis() const { return {&h, &f, g}; }
};

struct Context {
  const Samples& s;
  const NoiseModel& noise;
  const Options& o;
  std::vector<Cand> c;
  Vec u0;  // whitened baseline residual
  std::vector<int> seg;    // smoothing segment of each sample (its experiment/channel/phase)
  std::vector<int> width;  // smoothing half-width per sample

  // Simulation draw b: the whitened measurement-minus-baseline noise, and for each candidate in
  // `which` its re-drawn whitened signatures. Each noise vector has its own seed (draw, slot), so a
  // draw is the same whichever candidates it is asked for (common random numbers).
  struct Draw {
    Vec e;
    std::vector<Vec> h, f;  // parallel to `which`
  };
  // With estimated variances (noise_model.h), every run of the draw shares its true standard
  // deviations: one factor per segment, for the measurement's and for the model's noise.
  Draw draw(uint64_t b, const std::vector<size_t>& which) const {
    Rng r0(mix(o.seed, b, 0)), r1(mix(o.seed, b, 1)), rs(mix(o.seed, b, 1ull << 32));
    const bool estimated = !noise.dof_model().empty() || !noise.dof_meas().empty();
    const Vec fn = sd_factors(rs, noise.dof_model(), noise.sigma_model()), fm = sd_factors(rs, noise.dof_meas(), noise.sigma_meas());
    auto model_noise = [&](Rng& r) { return estimated ? noise.draw_model(r, fn) : noise.draw_model(r); };
    const Vec n0 = model_noise(r0), m = estimated ? noise.draw_meas(r1, fm) : noise.draw_meas(r1);
    Draw d;
    d.e = noise.whiten(minus(m, n0));
    for (size_t k : which) {
      Rng ra(mix(o.seed, b, 2 + 2 * k)), rb(mix(o.seed, b, 3 + 2 * k));
      const Vec da = smoothed(minus(model_noise(ra), n0), seg, width);
      const Vec db = smoothed(minus(model_noise(rb), n0), seg, width);
      Vec a = c[k].s1, bb = c[k].s2;
      for (size_t i = 0; i < a.size(); ++i) a[i] += da[i], bb[i] += db[i];
      d.h.push_back(noise.whiten(a));
      d.f.push_back(noise.whiten(bb));
    }
    return d;
  }

  Vec sd_factors(Rng& r, const Vec& dof, const Vec& sigma) const { return inference::sd_factors(r, dof, sigma, seg); }

  std::vector<Basis> observed(const std::vector<size_t>& which) const {
    std::vector<Basis> b;
    for (size_t k : which) b.push_back(c[k].basis());
    return b;
  }
  Vec model_change(const std::vector<size_t>& which, const Vec& z) const {  // whitened
    Vec v(u0.size(), 0.0);
    for (size_t j = 0; j < which.size(); ++j) add_q(v, c[which[j]].basis(), z[j]);
    return v;
  }
};

void set_probes(Cand& c, const Vec& y1, const Vec& y2, const Context& ctx) {
  c.s1 = smoothed(minus(y1, ctx.s.y0), ctx.seg, ctx.width);
  c.s2 = smoothed(minus(y2, ctx.s.y0), ctx.seg, ctx.width);
  c.h = ctx.noise.whiten(c.s1);
  c.f = ctx.noise.whiten(c.s2);
}

Geom geometry(const CandidateSpec& sp) {
  Geom g;
  g.zlo = sp.lo - sp.base, g.zhi = sp.hi - sp.base;
  if (g.zlo < 0 && g.zhi > 0) g.z1 = g.zlo, g.z2 = g.zhi;       // a parameter: either side of its value
  else if (g.zhi > 0) g.z1 = 0.5 * g.zhi, g.z2 = g.zhi;          // an effect (or a parameter at its low end)
  else g.z1 = g.zlo, g.z2 = 0.5 * g.zlo;                          // a parameter at its high end
  return g;
}

std::vector<Probe> probes_of(const Cand& c, size_t k) { return {{k, c.spec.base + c.g.z1}, {k, c.spec.base + c.g.z2}}; }
// (z1, z2 may lie inside the searched range: a refined candidate's probes; the search stays the range.)

void run_probes(Context& ctx, const std::vector<size_t>& which, const Oracle& oracle) {
  std::vector<Probe> p;
  for (size_t k : which)
    for (const auto& x : probes_of(ctx.c[k], k)) p.push_back(x);
  if (p.empty()) return;
  const auto y = oracle(p);
  if (y.size() != p.size()) throw std::logic_error("inference: the oracle returned " + std::to_string(y.size()) + " responses for " +
                                                   std::to_string(p.size()) + " probes");
  for (size_t j = 0; j < which.size(); ++j) set_probes(ctx.c[which[j]], y[2 * j], y[2 * j + 1], ctx);
}

// An optimum at an edge of the searched range, with chi2 still falling beyond: widen that side.
int edge_of(const Cand& c, double z) {
  const double tol = 1e-3 * (c.g.zhi - c.g.zlo);
  if (z > c.g.zhi - tol) return +1;
  if (z < c.g.zlo + tol && c.g.zlo < 0) return -1;
  return 0;
}

std::string fmt(double x, int digits = 3) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

}  // namespace

std::vector<GroupMisfit> group_misfit(const Vec& whitened, const std::vector<std::string>& where, double alpha) {
  std::vector<GroupMisfit> g;
  std::map<std::string, size_t> at;
  for (size_t i = 0; i < whitened.size(); ++i) {
    auto it = at.find(where[i]);
    if (it == at.end()) it = at.emplace(where[i], g.size()).first, g.push_back({where[i]});
    g[it->second].chi2 += whitened[i] * whitened[i], ++g[it->second].n;
  }
  for (auto& x : g) {
    x.p = calibration::chi2_p_value(x.chi2, static_cast<double>(x.n));
    x.flagged = x.p < alpha / static_cast<double>(g.size());
  }
  return g;
}

Result infer(const Samples& s, const NoiseModel& noise, const std::vector<CandidateSpec>& specs, const Oracle& oracle,
             const Options& o, std::ostream& log) {
  const size_t n = s.d.size();
  if (s.y0.size() != n || s.where.size() != n || s.experiment.size() != n || noise.size() != n)
    throw std::invalid_argument("inference: samples, model and noise model differ in size");
  const Smoothing plan = smoothing(s.where, noise, o.smooth);
  Context ctx{s, noise, o, {}, noise.whiten(minus(s.d, s.y0)), plan.seg, plan.width};
  for (const auto& sp : specs) {
    if (!(sp.lo <= sp.base && sp.base <= sp.hi && sp.lo < sp.hi))
      throw std::invalid_argument("inference: candidate " + sp.name + " needs lo <= base <= hi and lo < hi");
    ctx.c.push_back({sp, geometry(sp), {}, {}, {}, {}, 0, 0});
  }
  std::vector<size_t> all(ctx.c.size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = k;
  run_probes(ctx, all, oracle);

  Result res;
  res.n = n;
  res.chi2_base = dot(ctx.u0, ctx.u0);
  res.p_base = calibration::chi2_p_value(res.chi2_base, static_cast<double>(n));

  // Range edges first: a candidate that removes misfit at the edge of its range is probed further
  // out (geometric steps up to its limit) before anything is decided.
  for (int round = 0; round < o.max_widenings; ++round) {
    std::vector<size_t> widen;
    for (size_t k = 0; k < ctx.c.size(); ++k) {
      Cand& c = ctx.c[k];
      const Fit1 f = fit1(ctx.u0, c.basis());
      const int edge = edge_of(c, f.z);
      if (res.chi2_base - f.chi2 < o.widen_min_delta) continue;
      // An effect found far below its probes (a quarter of the upper one or less) is probed again
      // at the estimate and twice it: the quadratic through probes ten times the effect's size
      // misses a response that is not quadratic (a friction threshold), and with a strong
      // signal that model error, not the noise, would set the estimate.
      // Only for a strong signal (the probes are then chosen after seeing the data, which the
      // simulated null does not repeat: on noise this would make false alarms).
      if (edge == 0 && c.g.zlo == 0 && f.z > 0 && f.z < 0.25 * c.g.z2 && res.chi2_base - f.chi2 >= o.refine_min_delta) {
        c.g.z1 = f.z, c.g.z2 = 2 * f.z;
        ++c.refinements;
        widen.push_back(k);
        log << "diagnosis: " << c.spec.name << " fits at " << c.spec.base + f.z << " " << c.spec.unit << ", far below its probes: probed at "
            << c.spec.base + c.g.z1 << " and " << c.spec.base + c.g.z2 << "\n";
        continue;
      }
      if (edge == 0) continue;
      CandidateSpec& sp = c.spec;
      const double old_lo = sp.lo, old_hi = sp.hi;
      if (edge > 0) sp.hi = std::min(sp.limit_hi, sp.base + o.widen * (sp.hi - sp.base));
      else sp.lo = std::max(sp.limit_lo, sp.base - o.widen * (sp.base - sp.lo));
      if (sp.lo == old_lo && sp.hi == old_hi) continue;  // at its limit already
      c.g = geometry(sp);
      ++c.widenings;
      widen.push_back(k);
      log << "diagnosis: " << sp.name << " fits at the edge of its range: widened to [" << sp.lo << ", " << sp.hi << "] " << sp.unit
          << "\n";
    }
    if (widen.empty()) break;
    run_probes(ctx, widen, oracle);
  }

  // Each candidate alone.
  res.candidates.resize(ctx.c.size());
  for (size_t k = 0; k < ctx.c.size(); ++k) {
    const Cand& c = ctx.c[k];
    CandidateResult& cr = res.candidates[k];
    cr.spec = c.spec, cr.widenings = c.widenings, cr.refinements = c.refinements;
    const Fit1 f = fit1(ctx.u0, c.basis());
    cr.value = cr.value_alone = c.spec.base + f.z;
    cr.delta_chi2 = res.chi2_base - f.chi2;
    const int edge = edge_of(c, f.z);
    cr.at_limit = edge != 0 && cr.delta_chi2 >= o.widen_min_delta &&
                  (edge > 0 ? c.spec.hi >= c.spec.limit_hi : c.spec.lo <= c.spec.limit_lo);
    Vec q(n, 0.0);
    add_q(q, Basis{&c.s1, &c.s2, c.g}, f.z);
    cr.signature = q;
    Vec after = ctx.u0;
    add_q(after, c.basis(), f.z, -1);
    std::map<std::string, double> by;
    for (size_t i = 0; i < n; ++i) {
      if (!by.count(s.where[i])) cr.explained.push_back({s.where[i], 0.0});
      by[s.where[i]] += ctx.u0[i] * ctx.u0[i] - after[i] * after[i];
    }
    for (auto& [w, x] : cr.explained) x = by[w];
  }
  res.ranking = all;
  std::stable_sort(res.ranking.begin(), res.ranking.end(),
                   [&](size_t a, size_t b) { return res.candidates[a].delta_chi2 > res.candidates[b].delta_chi2; });

  // Forward selection, each step tested against its simulated null.
  std::vector<size_t> sel;
  Vec zsel;
  std::vector<int> local_exceed(ctx.c.size(), 0);
  // No more candidates than samples: K values fitted to K samples can leave a zero misfit by
  // construction; then "what remains is noise" tests nothing, and the verdict says UNDETERMINED
  // (a shear test's cohesion and friction angle are 2 samples).
  const size_t most_by_dof = n;
  bool stopped_by_dof = false;
  for (int step = 0; step < o.max_selected && sel.size() < ctx.c.size(); ++step) {
    if (sel.size() >= most_by_dof) {
      stopped_by_dof = true;
      break;
    }
    std::vector<size_t> rest;
    for (size_t k : all)
      if (std::find(sel.begin(), sel.end(), k) == sel.end()) rest.push_back(k);
    auto statistic = [&](const Vec& u, const std::vector<Basis>& bsel, const std::vector<Basis>& brest, Vec* per, size_t* arg) {
      const double chi_s = bsel.empty() ? dot(u, u) : fitn(u, bsel, zsel).chi2;
      double best = -INFINITY;
      for (size_t j = 0; j < brest.size(); ++j) {
        std::vector<Basis> b = bsel;
        b.push_back(brest[j]);
        Vec z0 = zsel;
        z0.push_back(0.0);
        const double d = chi_s - fitn(u, b, z0).chi2;
        if (per) (*per)[j] = d;
        if (d > best) best = d, *arg = j;
      }
      return best;
    };
    size_t arg = 0;
    Vec observed_delta(rest.size());
    const double t_obs = statistic(ctx.u0, ctx.observed(sel), ctx.observed(rest), &observed_delta, &arg);
    const Vec truth = ctx.model_change(sel, zsel);
    std::vector<size_t> need = sel;
    need.insert(need.end(), rest.begin(), rest.end());
    Vec tstar(o.null_draws);
    for (int b = 0; b < o.null_draws; ++b) {
      const auto d = ctx.draw(static_cast<uint64_t>(b) + 1000003ull * step, need);
      Vec u = d.e;
      for (size_t i = 0; i < n; ++i) u[i] += truth[i];
      std::vector<Basis> bsel, brest;
      for (size_t j = 0; j < need.size(); ++j) (j < sel.size() ? bsel : brest).push_back({&d.h[j], &d.f[j], ctx.c[need[j]].g});
      Vec per(rest.size());
      size_t a = 0;
      tstar[b] = statistic(u, bsel, brest, step == 0 ? &per : nullptr, &a);
      if (step == 0)
        for (size_t j = 0; j < rest.size(); ++j) local_exceed[rest[j]] += per[j] >= observed_delta[j];
    }
    Step st;
    st.candidate = rest[arg];
    st.delta_chi2 = t_obs;
    st.p_value = (1.0 + std::count_if(tstar.begin(), tstar.end(), [&](double x) { return x >= t_obs; })) / (1.0 + o.null_draws);
    Vec sorted = tstar;
    std::sort(sorted.begin(), sorted.end());
    st.threshold = sorted[std::min(sorted.size() - 1, static_cast<size_t>(std::ceil((1 - o.alpha) * sorted.size())) - 1)];
    st.accepted = st.p_value < o.alpha;
    res.steps.push_back(st);
    log << "diagnosis step " << step + 1 << ": best " << ctx.c[st.candidate].spec.name << " removes " << fmt(t_obs, 4)
        << " (null " << 100 * (1 - o.alpha) << " % quantile " << fmt(st.threshold, 4) << ", p = " << fmt(st.p_value, 3) << ")"
        << (st.accepted ? ": selected" : ": stop") << "\n";
    if (!st.accepted) break;
    sel.push_back(st.candidate);
    zsel.push_back(0.0);
    zsel = fitn(ctx.u0, ctx.observed(sel), zsel).z;
  }
  for (size_t k = 0; k < ctx.c.size(); ++k)
    res.candidates[k].p_local = (1.0 + local_exceed[k]) / (1.0 + o.null_draws);
  res.selected = sel;
  res.stopped_by_dof = stopped_by_dof;
  if (!sel.empty() && sel.size() >= n)
    res.warnings.push_back(std::to_string(sel.size()) + " value(s) fitted to " + std::to_string(n) +
                           " measured sample(s): no degree of freedom is left to test what remains" +
                           (stopped_by_dof ? " (forward selection stopped there)" : std::string()) +
                           "; measure more (another normal stress, another test) to tell these candidates apart");

  // Intervals by test inversion: for candidate k (with the selected others refitted jointly), the
  // truths z for which the estimate's simulated distribution holds the observed one.
  const double tail = 1 - o.level;
  auto intervals = [&](const std::vector<size_t>& which) {
  for (size_t k : which) {
    if (!o.intervals) break;
    std::vector<size_t> with;
    for (size_t j : sel)
      if (j != k) with.push_back(j);
    with.push_back(k);
    const bool chosen = std::find(sel.begin(), sel.end(), k) != sel.end();
    Vec z0(with.size(), 0.0);
    for (size_t j = 0; j + 1 < with.size(); ++j) z0[j] = zsel[std::find(sel.begin(), sel.end(), with[j]) - sel.begin()];
    const FitN obs = fitn(ctx.u0, ctx.observed(with), z0);
    const double zhat = obs.z.back();
    Vec others(n, 0.0);
    for (size_t j = 0; j + 1 < with.size(); ++j) add_q(others, ctx.c[with[j]].basis(), obs.z[j]);
    std::vector<Context::Draw> draws;
    for (int b = 0; b < o.interval_draws; ++b) draws.push_back(ctx.draw(7777777ull + b, with));
    const Cand& c = ctx.c[k];
    auto estimates = [&](double z) {  // the estimator's draws when the truth is z
      Vec est;
      for (const auto& d : draws) {
        Vec u = d.e;
        for (size_t i = 0; i < n; ++i) u[i] += others[i];
        add_q(u, c.basis(), z);
        std::vector<Basis> b;
        for (size_t j = 0; j < with.size(); ++j) b.push_back({&d.h[j], &d.f[j], ctx.c[with[j]].g});
        Vec start = obs.z;
        start.back() = z;
        est.push_back(fitn(u, b, start).z.back());
      }
      return est;
    };
    auto frac = [&](double z, bool above) {
      const Vec e = estimates(z);
      return static_cast<double>(std::count_if(e.begin(), e.end(), [&](double x) { return above ? x >= zhat : x <= zhat; })) /
             static_cast<double>(e.size());
    };
    // The largest z whose estimates fall at or below zhat with probability >= a (decreasing in z).
    auto upper_bound = [&](double a, bool* open) {
      double lo = zhat, hi = c.g.zhi;
      if (frac(hi, false) >= a) return *open = true, hi;
      for (int it = 0; it < 22; ++it) {
        const double mid = 0.5 * (lo + hi);
        (frac(mid, false) >= a ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    };
    auto lower_bound = [&](double a) {
      double lo = c.g.zlo, hi = zhat;
      if (frac(lo, true) >= a) return lo;
      for (int it = 0; it < 22; ++it) {
        const double mid = 0.5 * (lo + hi);
        (frac(mid, true) >= a ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    };
    CandidateResult& cr = res.candidates[k];
    bool open = false;
    cr.value = c.spec.base + zhat;
    if (chosen || !c.spec.effect) {
      cr.lower = c.spec.base + lower_bound(0.5 * tail);
      cr.upper = c.spec.base + upper_bound(0.5 * tail, &open);
    } else {
      cr.lower = c.spec.lo;
      cr.upper = c.spec.base + upper_bound(tail, &open);
    }
    cr.upper_open = open;
  }
  };
  // A selected candidate must also be one whose interval excludes its absence (an effect's 0, a
  // parameter's model value): the look-elsewhere test alone can pass a fit whose strength the
  // data do not bound away from nothing. The first that fails ends the selection there.
  for (;;) {
    intervals(sel);
    size_t drop = sel.size();
    for (size_t j = 0; j < sel.size() && o.intervals; ++j) {
      const auto& cr = res.candidates[sel[j]];
      if (cr.lower <= cr.spec.base && cr.spec.base <= cr.upper) {
        drop = j;
        break;
      }
    }
    if (drop == sel.size()) break;
    const auto& cr = res.candidates[sel[drop]];
    res.warnings.push_back(cr.spec.name + " removes more than the simulated null allows (p = " + fmt(res.steps[drop].p_value) +
                           ") but its " + fmt(100 * o.level, 3) + " % interval [" + fmt(cr.lower) + ", " + fmt(cr.upper) + "] holds " +
                           (cr.spec.effect ? "no effect (0)" : "the model's own value " + fmt(cr.spec.base)) + ": not supported");
    res.steps[drop].accepted = false;
    res.steps[drop].interval_holds_base = true;
    res.steps.resize(drop + 1);
    sel.resize(drop);
    zsel.resize(drop);
    if (!sel.empty()) zsel = fitn(ctx.u0, ctx.observed(sel), zsel).z;
    res.selected = sel;
  }
  std::vector<size_t> others;  // the selected ones have theirs from the loop above, with the final selection
  for (size_t k : all)
    if (std::find(sel.begin(), sel.end(), k) == sel.end()) others.push_back(k);
  intervals(others);
  // What remains after the selected candidates.
  res.selected_change.assign(n, 0.0);
  for (size_t j = 0; j < sel.size(); ++j) add_q(res.selected_change, Basis{&ctx.c[sel[j]].s1, &ctx.c[sel[j]].s2, ctx.c[sel[j]].g}, zsel[j]);
  Vec r = ctx.u0;
  for (size_t j = 0; j < sel.size(); ++j) add_q(r, ctx.c[sel[j]].basis(), zsel[j], -1);
  res.chi2_final = dot(r, r);
  // Its p-values by simulation too: the fitted model's own signature noise is part of what remains.
  // One test of "the misfit that remains is noise" over the total and every group, of size alpha:
  // the min-p statistic, its null from the same draws (Westfall & Young 1993, Resampling-based
  // multiple testing, 2.6): a group's p adjusted is the chance that the smallest of the G + 1
  // simulated p-values falls at or below its own. The baseline's total by simulation as well.
  res.remaining = group_misfit(r, s.where, o.alpha);
  {
    const size_t groups = res.remaining.size(), cols = groups + 1;  // the groups, then the total
    std::vector<Vec> x(cols, Vec(o.null_draws));
    int exceed_base = 0;
    const Vec truth = ctx.model_change(sel, zsel);
    for (int b = 0; b < o.null_draws; ++b) {
      const auto d = ctx.draw(55555555ull + b, sel);
      exceed_base += dot(d.e, d.e) >= res.chi2_base;
      Vec u = d.e;
      for (size_t i = 0; i < n; ++i) u[i] += truth[i];
      std::vector<Basis> bs;
      for (size_t j = 0; j < sel.size(); ++j) bs.push_back({&d.h[j], &d.f[j], ctx.c[sel[j]].g});
      const Vec z = bs.empty() ? Vec{} : fitn(u, bs, zsel).z;
      for (size_t j = 0; j < bs.size(); ++j) add_q(u, bs[j], z[j], -1);
      const auto g = group_misfit(u, s.where, 1);
      double total = 0;
      for (size_t k = 0; k < groups; ++k) x[k][b] = g[k].chi2, total += g[k].chi2;
      x[groups][b] = total;
    }
    const double B = o.null_draws;
    auto p_of = [&](size_t col, double v) {  // simulated p of a value of component col
      return (1.0 + std::count_if(x[col].begin(), x[col].end(), [&](double y) { return y >= v; })) / (1.0 + B);
    };
    Vec minp(o.null_draws, 1.0);
    for (size_t k = 0; k < cols; ++k) {
      Vec sorted = x[k];
      std::sort(sorted.begin(), sorted.end());
      for (int b = 0; b < o.null_draws; ++b) {  // its rank among the draws, as a p-value
        const double ge = static_cast<double>(sorted.end() - std::lower_bound(sorted.begin(), sorted.end(), x[k][b]));
        minp[b] = std::min(minp[b], ge / (1.0 + B));
      }
    }
    auto adjusted = [&](double p) {
      return (1.0 + std::count_if(minp.begin(), minp.end(), [&](double m) { return m <= p; })) / (1.0 + B);
    };
    res.p_misfit = 1;
    for (size_t k = 0; k < groups; ++k) {
      res.remaining[k].p = p_of(k, res.remaining[k].chi2);
      res.remaining[k].p_adjusted = adjusted(res.remaining[k].p);
      res.remaining[k].flagged = res.remaining[k].p_adjusted < o.alpha;
      res.p_misfit = std::min(res.p_misfit, res.remaining[k].p_adjusted);
    }
    res.p_final = p_of(groups, res.chi2_final);
    res.p_misfit = std::min(res.p_misfit, adjusted(res.p_final));
    res.p_base = (1.0 + exceed_base) / (1.0 + B);
  }
  const double excess = res.chi2_base - static_cast<double>(n);
  res.explained_fraction = excess > 2 * std::sqrt(2.0 * n) ? std::min(1.0, (res.chi2_base - res.chi2_final) / excess) : NAN;
  {
    const auto before = group_misfit(ctx.u0, s.experiment, 1), after = group_misfit(r, s.experiment, 1);
    for (size_t g = 0; g < before.size(); ++g) res.by_experiment_change.push_back({before[g].where, before[g].chi2 - after[g].chi2, before[g].n, 1, false});
  }
  res.fully_explained = res.p_misfit >= o.alpha;
  // As many values as samples and nothing left over: the zero misfit tests nothing. Misfit that
  // remains even then is real (the candidates cannot reach the data): PARTIAL or UNEXPLAINED below.
  res.undetermined = !sel.empty() && sel.size() >= n && res.fully_explained;

  // Warnings: limits, confounded pairs, an experiment made worse.
  for (size_t k = 0; k < ctx.c.size(); ++k)
    if (res.candidates[k].at_limit)
      // The value alone (what hit the limit), not the joint one the table shows beside the selected.
      // Which end: a parameter at its lowest (a strength at 0) is asked for less than it can be.
      res.warnings.push_back(ctx.c[k].spec.name + ": its best value alone is at the limit of what " + ctx.c[k].spec.param +
                             " allows (" + fmt(res.candidates[k].value_alone) + " " + ctx.c[k].spec.unit + "): the data ask for " +
                             (res.candidates[k].value_alone <= 0.5 * (ctx.c[k].spec.lo + ctx.c[k].spec.hi)
                                  ? "less than it can be"
                                  : "more than this effect can give") +
                             "; another form of it is likely");
  for (size_t k : sel)
    for (size_t j : all) {
      if (j == k || res.candidates[j].p_local >= o.alpha) continue;
      // Their signatures at the values each fits alone (the full-range one when that is zero).
      auto shape = [&](size_t c) {
        Vec w = noise.whiten(res.candidates[c].signature);
        return dot(w, w) > 0 ? w : ctx.c[c].f;
      };
      const Vec a = shape(k), b = shape(j);
      const double na = std::sqrt(dot(a, a)), nb = std::sqrt(dot(b, b));
      if (!(na > 0 && nb > 0)) continue;
      const double corr = dot(a, b) / (na * nb);
      if (std::fabs(corr) < o.confounded) continue;
      std::map<std::string, double> sep;  // where the normalised signatures differ most
      for (size_t i = 0; i < n; ++i) sep[s.where[i]] += std::pow(a[i] / na - (corr > 0 ? 1 : -1) * b[i] / nb, 2);
      const auto best = std::max_element(sep.begin(), sep.end(), [](auto& x, auto& y) { return x.second < y.second; });
      res.warnings.push_back(ctx.c[k].spec.name + " and " + ctx.c[j].spec.name + " are confounded in these data (signature correlation " +
                             fmt(corr, 3) + "; " + ctx.c[j].spec.name + " alone removes " + fmt(res.candidates[j].delta_chi2, 3) +
                             "): they differ most in " + best->first + "; an experiment that resolves that part better would separate them");
    }
  // A candidate that alone explains the data about as well as a selected one (a likelihood ratio
  // below 10, Jeffreys' "strong" evidence) cannot be told apart from it in these data.
  std::vector<std::string> rivals;
  if (!sel.empty()) {
    const size_t k = sel.front();
    for (size_t j : all) {
      if (j == k || std::find(sel.begin(), sel.end(), j) != sel.end() || res.candidates[j].p_local >= o.alpha) continue;
      if (res.candidates[k].delta_chi2 - res.candidates[j].delta_chi2 >= 2 * std::log(10.0)) continue;
      const Vec a = noise.whiten(res.candidates[k].signature), b = noise.whiten(res.candidates[j].signature);
      const double na = std::sqrt(dot(a, a)), nb = std::sqrt(dot(b, b));
      std::string where = "every part alike";
      double corr = 0;
      if (na > 0 && nb > 0) {
        corr = dot(a, b) / (na * nb);
        std::map<std::string, double> sep;
        for (size_t i = 0; i < n; ++i) sep[s.where[i]] += std::pow(a[i] / na - (corr > 0 ? 1 : -1) * b[i] / nb, 2);
        where = std::max_element(sep.begin(), sep.end(), [](auto& x, auto& y) { return x.second < y.second; })->first;
      }
      rivals.push_back(ctx.c[j].spec.name + " (removes " + fmt(res.candidates[j].delta_chi2, 3) + " alone against " +
                       fmt(res.candidates[k].delta_chi2, 3) + ")");
      res.warnings.push_back(ctx.c[k].spec.name + " and " + ctx.c[j].spec.name + " explain these data about equally well (chi2 removed " +
                             fmt(res.candidates[k].delta_chi2, 3) + " and " + fmt(res.candidates[j].delta_chi2, 3) +
                             ", signature correlation " + fmt(corr, 2) + "): they differ most in " + where +
                             "; a test that resolves that part better would tell them apart");
    }
  }
  for (size_t j = 0; j < sel.size(); ++j) {
    Vec after = ctx.u0;
    add_q(after, ctx.c[sel[j]].basis(), zsel[j], -1);
    const auto b0 = group_misfit(ctx.u0, s.experiment, 1), b1 = group_misfit(after, s.experiment, 1);
    std::string helps, hurts;
    for (size_t g = 0; g < b0.size(); ++g) {
      const double d = b0[g].chi2 - b1[g].chi2;
      if (d > 3.84) helps += (helps.empty() ? "" : ", ") + b0[g].where + " (-" + fmt(d, 3) + ")";
      if (d < -3.84) hurts += (hurts.empty() ? "" : ", ") + b0[g].where + " (+" + fmt(-d, 3) + ")";
    }
    if (!hurts.empty())
      res.warnings.push_back(ctx.c[sel[j]].spec.name + " is inconsistent across experiments: it helps " + (helps.empty() ? "none" : helps) +
                             " but makes " + hurts + " worse (chi2)");
  }

  // The verdict, in words that do not overstate.
  std::ostringstream v;
  auto where_list = [&](const std::vector<GroupMisfit>& g) {
    std::vector<GroupMisfit> f;
    for (const auto& x : g)
      if (x.flagged) f.push_back(x);
    std::sort(f.begin(), f.end(), [](auto& a, auto& b) { return a.chi2 / a.n > b.chi2 / b.n; });
    std::string out;
    for (const auto& x : f) out += (out.empty() ? "" : ", ") + x.where + " (chi2/n " + fmt(x.chi2 / x.n, 3) + ")";
    return out;
  };
  auto item = [&](size_t k) {
    const auto& c = res.candidates[k];
    std::string t = c.spec.name + ": " + c.spec.param + " = " + fmt(c.value) + " [" + fmt(c.lower) + ", " + fmt(c.upper) +
                    (c.upper_open ? "+" : "") + "] " + c.spec.unit + " (" + fmt(100 * o.level, 3) + " %)";
    t += c.spec.effect ? ", a missing effect" : ", mis-calibrated (the model has " + fmt(c.spec.base) + ")";
    return t;
  };
  const double per_base = res.chi2_base / std::max<size_t>(n, 1), per_final = res.chi2_final / std::max<size_t>(n, 1);
  if (res.undetermined) {
    v << "UNDETERMINED: ";
    for (size_t j = 0; j < sel.size(); ++j) v << (j ? "; " : "") << item(sel[j]);
    v << ". " << sel.size() << " value(s) fitted to " << n << " measured sample(s) (chi2/n " << fmt(per_base) << " -> "
      << fmt(per_final) << "): no degree of freedom is left to test them, so this is one answer the data allow, not the "
      << "answer; measure more (another normal stress, another test) to tell them apart";
  } else if (!sel.empty() && res.fully_explained) {
    v << "EXPLAINED: ";
    for (size_t j = 0; j < sel.size(); ++j) v << (j ? "; " : "") << item(sel[j]);
    v << ". The misfit that remains is noise (chi2/n " << fmt(per_base) << " -> " << fmt(per_final) << ", p = " << fmt(res.p_final) << ")";
    if (!rivals.empty()) {
      v << ". But these data hardly prefer it to";
      for (size_t j = 0; j < rivals.size(); ++j) v << (j ? "," : "") << " " << rivals[j];
      v << ": see the warnings for the part of the test that would separate them";
    }
  } else if (!sel.empty() && !(res.explained_fraction < 0.5)) {
    v << "PARTIAL: ";
    for (size_t j = 0; j < sel.size(); ++j) v << (j ? "; " : "") << item(sel[j]);
    v << ". Supported, but not the whole answer: it explains ";
    if (std::isfinite(res.explained_fraction)) v << fmt(100 * res.explained_fraction, 2) << " % of the excess misfit";
    else v << "part of the misfit";
    const std::string w = where_list(res.remaining);
    v << " (chi2/n " << fmt(per_base) << " -> " << fmt(per_final) << ", p = " << fmt(res.p_final) << "); unexplained misfit remains"
      << (w.empty() ? " overall" : " in " + w) << ": an effect outside the candidates, or a condition the model does not represent";
  } else if (res.steps.empty()) {
    v << (res.fully_explained ? "NOTHING MISSING" : "UNEXPLAINED") << ": no candidate to try (chi2/n " << fmt(per_base) << ", p = " << fmt(res.p_misfit) << ")";
  } else if (sel.empty() && res.fully_explained) {
    const auto& st = res.steps.front();
    v << "NOTHING MISSING: the residual is noise at the stated uncertainty and the model's scatter (chi2/n " << fmt(per_base)
      << ", p = " << fmt(res.p_misfit) << "); the best candidate, " << ctx.c[st.candidate].spec.name << ", removes " << fmt(st.delta_chi2);
    if (st.interval_holds_base)
      v << ", beyond the " << fmt(st.threshold) << " that a false-alarm rate of " << fmt(100 * o.alpha, 2) << " % over " << ctx.c.size()
        << " candidates needs (p = " << fmt(st.p_value) << "), but its " << fmt(100 * o.level, 3)
        << " % interval holds no change: the data do not bound it away from nothing";
    else
      v << ", below the " << fmt(st.threshold) << " that a false-alarm rate of " << fmt(100 * o.alpha, 2) << " % over " << ctx.c.size()
        << " candidates needs (p = " << fmt(st.p_value) << ")";
  } else {
    const std::string w = where_list(sel.empty() ? res.remaining : group_misfit(ctx.u0, s.where, o.alpha));
    v << "UNEXPLAINED: the misfit is real (chi2/n " << fmt(per_base) << ", p = " << fmt(sel.empty() ? res.p_misfit : res.p_base)
      << ") and no candidate explains it";
    if (!res.steps.empty())
      v << " (the best, " << ctx.c[res.steps.front().candidate].spec.name << ", removes " << fmt(res.steps.front().delta_chi2)
        << ", p = " << fmt(res.steps.front().p_value) << ")";
    if (!sel.empty()) {
      v << "; the best candidates remove misfit beyond noise but explain only " << fmt(100 * res.explained_fraction, 2)
        << " % of it, so none is the answer:";
      for (size_t j = 0; j < sel.size(); ++j) v << (j ? ";" : "") << " " << item(sel[j]);
    }
    v << "; the misfit lies" << (w.empty() ? " spread over every channel" : " in " + w)
      << ": an effect outside the library, or a condition the model does not represent";
  }
  res.verdict = v.str();
  return res;
}

}  // namespace dibble::loop::inference
