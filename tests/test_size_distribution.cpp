// Particle size distributions (dem/size_distribution.h): samples follow their targets by number
// (Kolmogorov-Smirnov against CDFs computed here independently: erf, Simpson quadrature, the
// d^-3 conversion) and by mass (bin mass fractions against the exact ones); discrete classes pass
// a chi-square test; a fill factory inserts the target and reports it; the same seed gives the same
// packing; bad psd keys name the key and what is allowed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>

#include "h5_reader.h"
#include "h5_writer.h"
#include "scenario.h"
#include "size_distribution.h"

using namespace dibble;
using SD = dem::SizeDistribution;

namespace {

std::vector<double> draw(const SD& d, int n, uint64_t seed = 7) {
  Rng rng(seed);
  std::vector<double> v(n);
  for (auto& x : v) x = d.sample_diameter(rng);
  return v;
}

// Kolmogorov-Smirnov distance between the sample's empirical CDF and `cdf`.
double ks(std::vector<double> x, const std::function<double(double)>& cdf) {
  std::sort(x.begin(), x.end());
  double dmax = 0;
  const double n = double(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double F = cdf(x[i]);
    dmax = std::max({dmax, std::abs(F - i / n), std::abs(F - (i + 1) / n)});
  }
  return dmax;
}
// Critical KS distance at alpha = 0.001 (asymptotic: 1.949 / sqrt(n); Massey 1951).
double ks_critical(size_t n) { return 1.949 / std::sqrt(double(n)); }

// Chi-square statistic of class counts against expected fractions.
double chi2(const std::vector<long>& counts, const std::vector<double>& frac) {
  long n = 0;
  for (long c : counts) n += c;
  double s = 0;
  for (size_t k = 0; k < counts.size(); ++k) s += std::pow(counts[k] - n * frac[k], 2) / (n * frac[k]);
  return s;
}

double Phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// Simpson's rule for the number CDF n(d) ∝ f_M(d) / d^3 on [lo, x], normalised over [lo, hi].
std::function<double(double)> number_cdf_from_mass_pdf(const std::function<double(double)>& fm, double lo, double hi) {
  auto integral = [fm, lo](double x) {
    const int n = 4000;
    const double h = (x - lo) / n;
    double s = 0;
    for (int k = 0; k <= n; ++k) {
      const double d = lo + k * h, w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
      s += w * fm(d) / (d * d * d);
    }
    return s * h / 3;
  };
  const double total = integral(hi);
  return [integral, total, lo](double x) { return x <= lo ? 0.0 : integral(x) / total; };
}

}  // namespace

TEST(SizeDistribution, DiscreteByMassPassesChiSquareInCountAndMatchesMassFractions) {
  // Three sieve classes of a sandy soil, by mass: 20 % of 2 mm, 50 % of 3 mm, 30 % of 4 mm.
  const std::vector<std::pair<double, double>> rows = {{2e-3, 0.2}, {3e-3, 0.5}, {4e-3, 0.3}};
  const SD d = SD::discrete(rows, SD::Basis::Mass);
  // Number fractions n_i ∝ w_i / d_i^3, computed here.
  std::vector<double> nf;
  double s = 0;
  for (auto [di, wi] : rows) nf.push_back(wi / (di * di * di)), s += nf.back();
  for (auto& x : nf) x /= s;
  const auto x = draw(d, 20000);
  std::vector<long> cnt(3, 0);
  std::vector<double> mass(3, 0.0);
  double mt = 0;
  for (double v : x) {
    const int k = v < 2.5e-3 ? 0 : v < 3.5e-3 ? 1 : 2;
    ++cnt[k], mass[k] += v * v * v, mt += v * v * v;
  }
  EXPECT_LT(chi2(cnt, nf), 13.82);  // chi-square, 2 degrees of freedom, alpha = 0.001
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(d.bins()[k].number_fraction, nf[k], 1e-12);
    EXPECT_NEAR(d.bins()[k].mass_fraction, rows[k].second, 1e-12);
    // The mass fraction's sampling sd here is about 0.004 (delta method on 20,000 draws).
    EXPECT_NEAR(mass[k] / mt, rows[k].second, 0.02) << "class " << k;
  }
  // The mean volume per particle, from the exact number fractions.
  double ev = 0;
  for (int k = 0; k < 3; ++k) ev += nf[k] * M_PI / 6 * std::pow(rows[k].first, 3);
  EXPECT_NEAR(d.mean_volume(), ev, 1e-12 * ev);
}

TEST(SizeDistribution, DiscreteByNumberIsItsOwnNumberFractions) {
  const SD d = SD::discrete({{1e-3, 1}, {2e-3, 1}}, SD::Basis::Number);
  EXPECT_NEAR(d.bins()[0].number_fraction, 0.5, 1e-12);
  EXPECT_NEAR(d.bins()[0].mass_fraction, 1.0 / 9.0, 1e-12);  // 1 : 8 by volume
  const auto x = draw(d, 10000);
  const long small = std::count(x.begin(), x.end(), 1e-3);
  EXPECT_LT(chi2({small, long(x.size()) - small}, {0.5, 0.5}), 10.83);  // 1 dof, alpha = 0.001
}

TEST(SizeDistribution, TruncatedNormalByNumberPassesKolmogorovSmirnov) {
  const double mu = 3e-3, sd = 0.6e-3, lo = 2e-3, hi = 4.5e-3;
  const SD d = SD::normal(mu, sd, lo, hi, SD::Basis::Number);
  const auto x = draw(d, 20000);
  auto cdf = [&](double v) {
    return (Phi((v - mu) / sd) - Phi((lo - mu) / sd)) / (Phi((hi - mu) / sd) - Phi((lo - mu) / sd));
  };
  EXPECT_LT(ks(x, cdf), ks_critical(x.size()));
  for (double v : {2.2e-3, 3e-3, 4e-3}) EXPECT_NEAR(d.number_cdf(v), cdf(v), 1e-5);
  EXPECT_GE(*std::min_element(x.begin(), x.end()), lo);
  EXPECT_LE(*std::max_element(x.begin(), x.end()), hi);
}

TEST(SizeDistribution, LognormalByMassPassesKolmogorovSmirnovInCountAndMatchesInMass) {
  const double d50 = 3e-3, sg = 0.35, lo = 1.5e-3, hi = 6e-3;
  const SD d = SD::lognormal(d50, sg, lo, hi, SD::Basis::Mass);
  auto fm = [&](double v) { return std::exp(-0.5 * std::pow(std::log(v / d50) / sg, 2)) / v; };
  const auto ncdf = number_cdf_from_mass_pdf(fm, lo, hi);
  const auto x = draw(d, 20000);
  EXPECT_LT(ks(x, ncdf), ks_critical(x.size()));
  // Mass fractions of the report's bins against the exact truncated log-normal mass CDF.
  auto mcdf = [&](double v) {
    auto z = [&](double u) { return Phi(std::log(u / d50) / sg); };
    return (z(v) - z(lo)) / (z(hi) - z(lo));
  };
  ASSERT_EQ(d.bins().size(), 10u);
  double mt = 0;
  std::vector<double> mb(10, 0.0);
  for (double v : x) mb[d.bin_of(v)] += v * v * v, mt += v * v * v;
  for (size_t k = 0; k < 10; ++k) {
    const auto& b = d.bins()[k];
    EXPECT_NEAR(b.mass_fraction, mcdf(b.hi) - mcdf(b.lo), 2e-5) << "bin " << k;
    EXPECT_NEAR(mb[k] / mt, b.mass_fraction, 0.015) << "bin " << k;
  }
  EXPECT_NEAR(d.mass_cdf(d50), mcdf(d50), 2e-5);
}

TEST(SizeDistribution, SieveCurveDrawsTheMassBetweenSieves) {
  // A sandy loam's sieve analysis (cumulative mass passing), sizes in m.
  const std::vector<std::pair<double, double>> curve = {{1e-3, 0.0}, {2e-3, 0.25}, {3.15e-3, 0.70}, {5e-3, 1.0}};
  const SD d = SD::sieve(curve);
  EXPECT_TRUE(d.notes().empty());
  // Independent number CDF: the mass pdf is constant on each interval, the number pdf ∝ that / d^3.
  auto fm = [&](double v) {
    for (size_t k = 1; k < curve.size(); ++k)
      if (v <= curve[k].first) return (curve[k].second - curve[k - 1].second) / (curve[k].first - curve[k - 1].first);
    return 0.0;
  };
  const auto x = draw(d, 20000, 11);
  // (The pdf steps at the sieves; Simpson on each side of a step is exact enough at 4,000 points.)
  EXPECT_LT(ks(x, number_cdf_from_mass_pdf(fm, 1e-3, 5e-3)), ks_critical(x.size()));
  double mt = 0;
  std::vector<double> mb(3, 0.0);
  for (double v : x) mb[d.bin_of(v)] += v * v * v, mt += v * v * v;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(d.bins()[k].mass_fraction, curve[k + 1].second - curve[k].second, 1e-12);
    EXPECT_NEAR(mb[k] / mt, curve[k + 1].second - curve[k].second, 0.015);
    EXPECT_NEAR(d.mass_cdf(curve[k + 1].first), curve[k + 1].second, 1e-12);
  }
}

TEST(SizeDistribution, SieveCurveWithFinesSaysWhatIsNotDrawn) {
  const SD d = SD::sieve({{1e-3, 0.1}, {2e-3, 0.6}, {4e-3, 0.9}});
  ASSERT_EQ(d.notes().size(), 2u);
  EXPECT_NE(d.notes()[0].find("10.00 % of the mass passes the smallest sieve (1 mm)"), std::string::npos) << d.notes()[0];
  EXPECT_NE(d.notes()[1].find("10.00 % of the mass is retained on the largest sieve (4 mm)"), std::string::npos);
  EXPECT_NEAR(d.bins()[0].mass_fraction, 0.5 / 0.8, 1e-12);
}

TEST(SizeDistribution, BadParametersSayWhy) {
  auto msg = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg([] { SD::sieve({{1e-3, 0.5}, {2e-3, 0.4}}); }).find("passing must not decrease"), std::string::npos);
  EXPECT_NE(msg([] { SD::sieve({{2e-3, 0.0}, {1e-3, 1.0}}); }).find("sieve sizes must increase"), std::string::npos);
  EXPECT_NE(msg([] { SD::sieve({{1e-3, 0.0}, {2e-3, 1.5}}); }).find("fraction in [0, 1]"), std::string::npos);
  EXPECT_NE(msg([] { SD::discrete({{1e-3, 0.0}}, SD::Basis::Mass); }).find("every fraction is 0"), std::string::npos);
  EXPECT_NE(msg([] { SD::discrete({{1e-3, 1}, {1e-3, 2}}, SD::Basis::Mass); }).find("listed twice"), std::string::npos);
  EXPECT_NE(msg([] { SD::lognormal(3e-3, 0.3, 4e-3, 2e-3, SD::Basis::Mass); }).find("0 < d_min < d_max"), std::string::npos);
  EXPECT_NE(msg([] { SD::normal(3e-3, 0, 1e-3, 4e-3, SD::Basis::Mass); }).find("sd > 0"), std::string::npos);
}

namespace {
std::string fill_scenario(const std::string& psd_keys, int seed = 3, int count = 1500) {
  std::ostringstream s;
  s << R"([library]
materials = "builtin:seed"
[domain]
min = [-0.05, -0.05, -0.01]
max = [0.05, 0.05, 0.12]
[run]
end_time = 0.002
frame_interval = 0
progress_interval = 0
[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
[[factories]]
name = "soil"
type = "fill"
material = "soil"
region_min = [-0.04, -0.04, 0.005]
region_max = [0.04, 0.04, 0.1]
)" << "count = " << count << "\nseed = " << seed << "\n" << psd_keys;
  return s.str();
}
const std::string kThreeSizes = "psd = \"discrete\"\npsd_sizes = [[2e-3, 0.2], [3e-3, 0.5], [4e-3, 0.3]]\n";
}  // namespace

TEST(SizeDistribution, FillInsertsTheTargetByCountAndMassAndReportsIt) {
  const auto sc = app::load_scenario_text(fill_scenario(kThreeSizes), "fill.toml");
  auto sim = app::build_simulation(sc, 1);
  const auto& p = sim->system().particles();
  ASSERT_EQ(p.size(), 1500u);
  const auto* rep = sim->factories()[0].size_report();
  ASSERT_NE(rep, nullptr);
  std::vector<long> cnt(3, 0);
  std::vector<double> mass(3, 0.0);
  double mt = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const int k = p.r[i] < 1.25e-3 ? 0 : p.r[i] < 1.75e-3 ? 1 : 2;
    ++cnt[k], mass[k] += p.m[i], mt += p.m[i];
  }
  EXPECT_EQ(cnt, rep->count);
  const double w[3] = {0.2, 0.5, 0.3};
  double s = 0, nf[3];
  for (int k = 0; k < 3; ++k) s += (nf[k] = w[k] / std::pow(2e-3 + 1e-3 * k, 3));
  EXPECT_LT(chi2(cnt, {nf[0] / s, nf[1] / s, nf[2] / s}), 13.82);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mass[k] / mt, w[k], 0.05) << "class " << k;  // sd about 0.015 at 1,500
  // The report is printed with the run's summary and written to the results file.
  const std::string dir = ::testing::TempDir() + "psd_fill";
  std::filesystem::create_directories(dir);
  {
    dem::H5Writer out(dir + "/r.h5", sc.text, "", 1);
    std::ostringstream log;
    const auto r = sim->run(&out, log);
    EXPECT_NE(log.str().find("factory soil size distribution, inserted against target (1500 particles)"), std::string::npos)
        << log.str();
    EXPECT_NE(r.summary.find("largest mass-fraction difference"), std::string::npos);
  }
  const auto series = dem::H5Reader(dir + "/r.h5").series("psd_soil");
  ASSERT_EQ(series.rows(), 3u);
  const int im = series.column("inserted_mass_fraction"), tm = series.column("target_mass_fraction");
  const int ic = series.column("inserted_count");
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(series.at(k, tm), w[k], 1e-12);
    EXPECT_NEAR(series.at(k, im), mass[k] / mt, 1e-9);
    EXPECT_EQ(series.at(k, ic), double(cnt[k]));
  }
}

TEST(SizeDistribution, SameSeedSamePackingOtherSeedAnother) {
  const std::string keys = "psd = \"lognormal\"\npsd_median = 3e-3\npsd_sigma = 0.3\npsd_min = 2e-3\npsd_max = 5e-3\n";
  auto positions = [&](int seed) {
    auto sim = app::build_simulation(app::load_scenario_text(fill_scenario(keys, seed, 800), "fill.toml"), 1);
    std::vector<double> v;
    for (size_t i = 0; i < sim->system().particles().size(); ++i) {
      const auto& p = sim->system().particles();
      v.insert(v.end(), {p.x[i].x(), p.x[i].y(), p.x[i].z(), p.r[i]});
    }
    return v;
  };
  const auto a = positions(3), b = positions(3), c = positions(4);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(SizeDistribution, ScenarioKeysAreCheckedWithFileLineAndWhatIsAllowed) {
  auto error_of = [](const std::string& keys) {
    try {
      app::load_scenario_text(fill_scenario(keys), "fill.toml");
    } catch (const app::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of(kThreeSizes), "");
  EXPECT_NE(error_of("psd = \"sieve\"\npsd_sizes = [[1e-3, 0.5], [2e-3, 0.4]]\n")
                .find("fill.toml:24:13: factories.psd = \"sieve\": row 2: passing must not decrease"),
            std::string::npos)
      << error_of("psd = \"sieve\"\npsd_sizes = [[1e-3, 0.5], [2e-3, 0.4]]\n");
  EXPECT_NE(error_of(kThreeSizes + "radius = 0.001\n").find("has both psd = \"discrete\" and radius"), std::string::npos);
  EXPECT_NE(error_of("psd = \"lognormal\"\npsd_median = 3e-3\npsd_min = 2e-3\npsd_max = 5e-3\n")
                .find("psd = \"lognormal\" needs factories.psd_sigma"),
            std::string::npos);
  EXPECT_NE(error_of("psd = \"discrete\"\npsd_sizes = [[2e-3, 1.0]]\npsd_mean = 1e-3\n")
                .find("factories.psd_mean does not apply to psd = \"discrete\" (it uses psd_basis, psd_sizes)"),
            std::string::npos);
  EXPECT_NE(error_of("psd_sizes = [[2e-3, 1.0]]\nradius = 0.001\n").find("factories.psd_sizes needs a size distribution"),
            std::string::npos);
  EXPECT_NE(error_of("psd = \"sieve\"\npsd_basis = \"number\"\npsd_sizes = [[1e-3, 0.0], [2e-3, 1.0]]\n")
                .find("a sieve curve is a mass distribution"),
            std::string::npos);
  EXPECT_NE(error_of("psd = \"discrete\"\npsd_sizes = [[2e-3, 1.0, 3.0]]\n").find("rows are [diameter [m], fraction], not 3 values"),
            std::string::npos);
  EXPECT_NE(error_of("psd = \"lognorml\"\n").find("did you mean 'lognormal'"), std::string::npos);
}

#include "repose_test.h"
#include "shear_test.h"

TEST(SizeDistribution, VirtualTestsTakeAPsdFile) {
  const std::string dir = ::testing::TempDir() + "psd_file";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir + "/soil.toml") << "# a sieve analysis\npsd = \"sieve\"\npsd_sizes = [[1.6e-3, 0.0], [2e-3, 0.4], [2.5e-3, 1.0]]\n";
    std::ofstream(dir + "/bad.toml") << "psd = \"sieve\"\nradius = 0.001\n";
  }
  experiments::ReposeSpec r;
  experiments::set_repose_param(r, "psd_file=" + dir + "/soil.toml");
  const auto sc = app::load_scenario_text(experiments::repose_scenario(r), "repose.toml");
  ASSERT_EQ(sc.factories.size(), 1u);
  ASSERT_TRUE(sc.factories[0].radius.psd);
  EXPECT_NEAR(sc.factories[0].radius.r_min, 0.8e-3, 1e-15);
  EXPECT_NEAR(sc.factories[0].radius.r_max, 1.25e-3, 1e-15);
  experiments::ShearSpec s;
  experiments::set_shear_param(s, "psd_file=" + dir + "/soil.toml");
  const auto ss = app::load_scenario_text(experiments::shear_scenario(s, 100e3), "shear.toml");
  ASSERT_TRUE(ss.factories[0].radius.psd);
  EXPECT_NEAR(ss.factories[0].radius.psd->bins()[1].mass_fraction, 0.6, 1e-12);
  // Without it, the tests keep their radii within 5 % (the same text as before).
  EXPECT_NE(experiments::repose_scenario(experiments::ReposeSpec()).find("radius_min = 0.00095\nradius_max = 0.00105\n"),
            std::string::npos);
  try {
    experiments::set_repose_param(r, "psd_file=" + dir + "/bad.toml");
    FAIL() << "a psd file with a radius key was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:2: 'radius' is not a psd key"), std::string::npos) << e.what();
  }
  EXPECT_THROW(experiments::set_shear_param(s, "psd_file=" + dir + "/none.toml"), std::invalid_argument);
}

TEST(SizeDistribution, PourInsertsTheTargetOverItsWindowAndReportsAtItsEnd) {
  // A log-normal soil by mass poured for 0.05 s: the report, printed when the pour ends, counts
  // every particle, and its mass fractions match the target within the sampling error.
  std::string text = fill_scenario("psd = \"lognormal\"\npsd_median = 2.5e-3\npsd_sigma = 0.25\npsd_min = 1.6e-3\npsd_max = 4e-3\n");
  text.replace(text.find("type = \"fill\""), 13, "type = \"pour\"");
  text.replace(text.find("count = 1500"), 12, "mass_rate = 0.4\nstart = 0.0\nend = 0.05\ninterval = 0.005");
  text.replace(text.find("end_time = 0.002"), 16, "end_time = 0.06");
  const auto sc = app::load_scenario_text(text, "pour.toml");
  auto sim = app::build_simulation(sc, 1);
  std::ostringstream log;
  sim->run(nullptr, log);
  const auto& f = sim->factories()[0];
  ASSERT_TRUE(f.finished());
  const auto* rep = f.size_report();
  ASSERT_NE(rep, nullptr);
  long n = 0;
  for (long c : rep->count) n += c;
  EXPECT_EQ(n, f.inserted());
  EXPECT_GT(n, 500);
  EXPECT_NE(log.str().find("factory soil size distribution, inserted against target (" + std::to_string(n) + " particles)"),
            std::string::npos)
      << log.str();
  double mt = 0;
  for (double m : rep->mass) mt += m;
  EXPECT_NEAR(mt, f.inserted_mass(), 1e-12 * mt);
  for (size_t k = 0; k < rep->target.size(); ++k)
    EXPECT_NEAR(rep->mass[k] / mt, rep->target[k].mass_fraction, 0.05) << "bin " << k;  // sd <= 0.02 here
}
