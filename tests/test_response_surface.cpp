// Response surfaces, ANOVA and optimisation (calibration/), against hand calculation and the seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "cli_helpers.h"
#include "design.h"
#include "experiment_type.h"
#include "lab.h"
#include "optimise.h"
#include "response_surface.h"

using namespace dibble::calibration;

namespace {

const AnovaRow& row(const Fit& f, const std::string& source) {
  for (const auto& r : f.anova)
    if (r.source == source) return r;
  throw std::runtime_error("no ANOVA row " + source);
}

std::vector<Factor> seed_factors() {
  return {{"pairs.soil-soil.restitution", 0.15, 0.75},
          {"pairs.soil-steel.restitution", 0.2, 0.5},
          {"pairs.soil-steel.friction", 0.5, 1.2},
          {"pairs.soil-steel.rolling_friction", 0.05, 0.2}};
}

// The seed's Table 4: coded levels (centre of D printed 0.13 = 0.125 rounded) and angles.
void seed_table4(std::vector<std::vector<double>>& x, std::vector<double>& y) {
  std::ifstream f(std::string(DIBBLE_SOURCE_DIR) + "/calibration/data/seed_table4.csv");
  ASSERT_TRUE(f.good());
  const auto F = seed_factors();
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("run", 0) == 0) continue;
    std::istringstream is(line);
    std::string tok;
    std::getline(is, tok, ',');
    std::vector<double> c;
    for (int i = 0; i < 4; ++i) {
      std::getline(is, tok, ',');
      c.push_back(std::round(F[i].coded(std::stod(tok))));
    }
    std::getline(is, tok, ',');
    x.push_back(c), y.push_back(std::stod(tok));
  }
}

}  // namespace

// Noiseless data of a known polynomial: the fit returns its coefficients exactly, in coded and in
// actual units, with zero residual.
TEST(ResponseSurface, RecoversPolynomialCoefficientsExactly) {
  const auto f = seed_factors();
  const Design d = box_behnken(f, 3);
  const auto terms = quadratic_terms(4);
  std::vector<double> truth;
  for (size_t k = 0; k < terms.size(); ++k) truth.push_back(0.5 * std::sin(1.0 + k));
  std::vector<double> y;
  for (const auto& x : d.coded) {
    double v = 0;
    for (size_t k = 0; k < terms.size(); ++k) {
      double t = truth[k];
      for (size_t i = 0; i < 4; ++i) t *= std::pow(x[i], terms[k][i]);
      v += t;
    }
    y.push_back(v);
  }
  const Fit fit = fit_response(f, d.coded, y, terms);
  for (size_t k = 0; k < terms.size(); ++k) EXPECT_NEAR(fit.coef[k], truth[k], 1e-12) << term_name(terms[k], letters(4));
  ASSERT_EQ(fit.coef_actual.size(), terms.size());
  for (size_t r = 0; r < d.runs(); ++r) {  // actual-unit coefficients give the same surface
    const auto a = d.actual(r);
    double v = 0;
    for (size_t k = 0; k < terms.size(); ++k) {
      double t = fit.coef_actual[k];
      for (size_t i = 0; i < 4; ++i) t *= std::pow(a[i], terms[k][i]);
      v += t;
    }
    EXPECT_NEAR(v, y[r], 1e-10);
  }
  EXPECT_NEAR(fit.r2, 1.0, 1e-12);
}

// A straight line through 6 points, two of them replicated, against the textbook formulas:
// b1 = Sxy/Sxx, SS_reg = b1^2 Sxx, SS_E = Syy - SS_reg, pure error from the replicates, F and p.
TEST(ResponseSurface, AnovaMatchesHandCalculation) {
  const std::vector<std::vector<double>> x{{-1}, {-1}, {0}, {0.5}, {1}, {1}};
  const std::vector<double> y{1.0, 1.4, 2.1, 2.2, 3.3, 2.9};
  const Fit fit = fit_response({{"x", -1, 1}}, x, y, linear_terms(1));
  double mx = 0, my = 0;
  for (size_t i = 0; i < 6; ++i) mx += x[i][0] / 6, my += y[i] / 6;
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < 6; ++i)
    sxx += std::pow(x[i][0] - mx, 2), sxy += (x[i][0] - mx) * (y[i] - my), syy += std::pow(y[i] - my, 2);
  const double b1 = sxy / sxx, ssr = b1 * b1 * sxx, sse = syy - ssr;
  EXPECT_NEAR(fit.coef[1], b1, 1e-12);
  EXPECT_NEAR(row(fit, "A").ss, ssr, 1e-12);
  EXPECT_NEAR(row(fit, "Residual").ss, sse, 1e-12);
  EXPECT_NEAR(row(fit, "A").f, ssr / (sse / 4), 1e-10);
  // Pure error: replicates at -1 (1.0, 1.4) and +1 (3.3, 2.9): 0.08 + 0.08 on 2 df.
  EXPECT_NEAR(row(fit, "Pure error").ss, 0.16, 1e-12);
  EXPECT_NEAR(row(fit, "Lack of fit").ss, sse - 0.16, 1e-12);
  EXPECT_EQ(row(fit, "Lack of fit").df, 2);
  // p of F(1, 4) at the value above, by the closed form for one numerator df:
  // P(F > f) = P(|t_4| > sqrt f), t_4's tail 1 - (u (6 + u^2... )) -> use the exact 4-df formula.
  const double t = std::sqrt(row(fit, "A").f), th = t / std::sqrt(4 + t * t);
  const double p = 1 - th * (1.5 - 0.5 * th * th);  // two-sided tail of Student t with 4 df
  EXPECT_NEAR(row(fit, "A").p, p, 1e-12);
  EXPECT_NEAR(fit.r2, ssr / syy, 1e-12);
  EXPECT_NEAR(fit.r2_adj, 1 - (sse / 4) / (syy / 5), 1e-12);
}

// The seed's Table 4 with its reduced cubic model (eq. 7) reproduces its Table 5 (every mean
// square and F value to the printed digits, the pure error of the 5 centre points) once runs 22 and
// 25 read 26.80 and 30.26; the table prints both 2.00 higher.
TEST(ResponseSurface, SeedTable4ReproducesTable5) {
  std::vector<std::vector<double>> x;
  std::vector<double> y;
  seed_table4(x, y);
  ASSERT_EQ(y.size(), 29u);
  y[21] = 26.80, y[24] = 30.26;
  const Fit fit = fit_response(seed_factors(), x, y, seed_reduced_cubic());
  std::printf("%s%s\n", fit.anova_table().c_str(), fit.equation_coded().c_str());
  struct Printed {
    const char* source;
    double ms, f;
  };
  // Table 5 (MS, F) as printed.
  for (const Printed& p : std::vector<Printed>{
           {"Model", 6.98, 47.52},  {"A", 8.79, 59.83},      {"B", 1.29, 8.77},       {"C", 3.12, 21.20},
           {"D", 6.79, 46.19},      {"AB", 1.55, 10.55},     {"AC", 0.87, 5.95},      {"AD", 1.36, 9.24},
           {"BC", 1.61, 10.98},     {"BD", 0.011, 0.075},    {"CD", 4.14, 28.19},     {"A^2", 25.12, 170.97},
           {"B^2", 17.95, 122.14},  {"C^2", 26.31, 179.03},  {"D^2", 14.91, 101.50},  {"A^2B", 1.11, 7.55},
           {"A^2C", 11.81, 80.38},  {"A^2D", 7.22, 49.14},   {"AB^2", 8.28, 56.37},   {"AC^2", 2.58, 17.54},
           {"B^2C", 2.34, 15.95},   {"B^2D", 0.68, 4.66},    {"BC^2", 0.29, 1.99},    {"A^2B^2", 0.026, 0.18},
           {"A^2C^2", 2.756e-3, 0.019}}) {
    EXPECT_NEAR(row(fit, p.source).ms, p.ms, 0.005 * p.ms + 0.006) << p.source;
    EXPECT_NEAR(row(fit, p.source).f, p.f, 0.005 * p.f + 0.006) << p.source;
  }
  EXPECT_NEAR(row(fit, "Pure error").ms, 0.15, 0.005);
  EXPECT_EQ(row(fit, "Residual").df, 4);
  // The seed prints the model's p as "< 0.0001", but F = 47.52 on (24, 4) degrees of freedom has
  // p = 0.00093 (its term p values, on (1, 4), agree with ours: A 0.0015, BD 0.7977).
  EXPECT_NEAR(row(fit, "Model").p, 0.00093, 2e-5);
  EXPECT_NEAR(row(fit, "A").p, 0.0015, 5e-5);
  EXPECT_NEAR(row(fit, "BD").p, 0.7977, 5e-4);
  // The seed's measured repose angle, 36.23 deg, as the target: out of the surface's reach inside the
  // factor ranges; the closest it gets is its maximum.
  const Optimum o = optimise_target(fit, 36.23);
  std::printf("%s\n", o.message.c_str());
  EXPECT_FALSE(o.reachable);
  EXPECT_NEAR(o.value, o.range_hi, 1e-9);
  EXPECT_LT(o.range_hi, 36.23);
}

// The seed's printed eq. (7) against its own printed Table 4: the equation's residuals are 2.00 at
// runs 22 and 25 (the two misprinted values) and 1.49 in size at the four A-B edge runs 2, 8, 18,
// 28, where A^2B = B: eq. (7)'s -0.75 A^2B should be +0.745. Elsewhere they are the pure error
// (centre runs) or below 0.02 (rounding of the printed coefficients).
TEST(ResponseSurface, SeedEquationDisagreesWithItsTableWhereAndByHowMuch) {
  std::vector<std::vector<double>> x;
  std::vector<double> y;
  seed_table4(x, y);
  Fit eq7 = fit_response(seed_factors(), x, y, seed_reduced_cubic());
  eq7.coef = {34.17, 1.48, 0.57,  -0.88, 1.30, 0.62, 0.47,  0.58, -0.64, -0.052, 1.02,  -3.50, -2.06,
              -2.50, -1.88, -0.75, 2.43, -1.90, -2.03, -1.14, 1.08, -0.59, -0.38, -0.16, 0.053};
  for (size_t r = 0; r < y.size(); ++r) {
    const double res = y[r] - eq7.predict_coded(x[r]);
    const int run = int(r) + 1;
    const bool centre = x[r] == std::vector<double>(4, 0.0);
    if (run == 22 || run == 25) EXPECT_NEAR(res, 2.0, 0.01) << run;
    else if (run == 2 || run == 18) EXPECT_NEAR(res, -1.49, 0.02) << run;
    else if (run == 8 || run == 28) EXPECT_NEAR(res, 1.49, 0.02) << run;
    else if (!centre) EXPECT_LT(std::fabs(res), 0.02) << run;
  }
  // The fit of the corrected data has +0.745 for A^2B and eq. (7)'s other coefficients (to 0.006).
  y[21] = 26.80, y[24] = 30.26;
  const Fit fit = fit_response(seed_factors(), x, y, seed_reduced_cubic());
  for (size_t k = 0; k < fit.terms.size(); ++k) {
    const std::string n = term_name(fit.terms[k], letters(4));
    if (n == "A^2B") EXPECT_NEAR(fit.coef[k], 0.745, 1e-9);
    else EXPECT_NEAR(fit.coef[k], eq7.coef[k], 0.006) << n;
  }
}

// The optimiser finds the analytic optimum of a known quadratic inside the bounds, reaches a target
// on its level set, and reports an unreachable target with the closest value and where it is.
TEST(ResponseSurface, OptimiserFindsAnalyticOptimum) {
  // y = 10 - (x1 - 0.3)^2 - 2 (x2 + 0.4)^2 + 0.5 x1 x2: maximum where the gradient vanishes.
  const std::vector<Factor> f{{"a", 0, 2}, {"b", 10, 20}};
  const Design d = central_composite(f, 3, true);
  std::vector<double> y;
  for (const auto& x : d.coded)
    y.push_back(10 - std::pow(x[0] - 0.3, 2) - 2 * std::pow(x[1] + 0.4, 2) + 0.5 * x[0] * x[1]);
  const Fit fit = fit_response(f, d.coded, y, quadratic_terms(2));
  // grad: -2(x1 - 0.3) + 0.5 x2 = 0, -4(x2 + 0.4) + 0.5 x1 = 0
  const double x2 = (0.5 * 0.6 / 2 - 1.6) / (4 - 0.125), x1 = 0.3 + 0.25 * x2;
  const Optimum top = optimise_extreme(fit, true);
  EXPECT_NEAR(top.coded[0], x1, 1e-6);
  EXPECT_NEAR(top.coded[1], x2, 1e-6);
  EXPECT_NEAR(top.actual[0], 1 + x1, 1e-6);  // actual = centre + coded x half range
  const Optimum t = optimise_target(fit, 9.0);
  EXPECT_TRUE(t.reachable);
  EXPECT_NEAR(t.value, 9.0, 1e-6);
  const Optimum out = optimise_target(fit, 11.0);
  EXPECT_FALSE(out.reachable);
  EXPECT_NEAR(out.value, top.value, 1e-9);
  EXPECT_NE(out.message.find("outside"), std::string::npos);
}

// The CLI: a Box-Behnken design file, and a fit of the shipped seed table with the optimum.
TEST(ResponseSurface, CalibrateCommandsWriteDesignAndFit) {
  const std::string dir = fresh_dir("dibble_calibrate");
  ASSERT_EQ(run_cli(dir, "calibrate design --factor a=0:1 --factor b=10:20 --factor c=-1:1 --centre 3 --out " + dir), 0)
      << read_text(dir + "/log.txt");
  const std::string design = read_text(dir + "/design.csv");
  EXPECT_EQ(std::count(design.begin(), design.end(), '\n'), 2 + 12 + 3);  // comment, header, 12 edges + 3 centres
  EXPECT_NE(design.find("\n13,centre,0,0,0,0.5,15,0\n"), std::string::npos) << design;
  ASSERT_EQ(run_cli(dir, "calibrate fit " + std::string(DIBBLE_SOURCE_DIR) +
                             "/calibration/data/seed_table4.csv --factor pairs.soil-soil.restitution=0.15:0.75 --factor "
                             "pairs.soil-steel.restitution=0.2:0.5 --factor pairs.soil-steel.friction=0.5:1.2 --factor "
                             "pairs.soil-steel.rolling_friction=0.05:0.2 --response repose_angle_deg --model seed-cubic "
                             "--snap-levels --target 36.23 --out " + dir + "/fit"),
            0)
      << read_text(dir + "/log.txt");
  const std::string log = read_text(dir + "/log.txt");
  EXPECT_NE(log.find("Pure error        0.58772    4"), std::string::npos) << log;
  EXPECT_NE(log.find("target 36.23 is outside what the surface reaches"), std::string::npos) << log;
  EXPECT_TRUE(std::filesystem::exists(dir + "/fit/fit.csv"));
  ASSERT_EQ(run_cli(dir, "calibrate optimise " + dir + "/fit --target 30 --maximise"), 0) << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("target 30 reached (30)"), std::string::npos) << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("largest response 34.62"), std::string::npos) << read_text(dir + "/log.txt");
  // Verification at the optimum for the measured 36.23 deg (out of reach: the surface's maximum),
  // with a small repose test: prediction, simulation and measurement side by side.
  ASSERT_EQ(run_cli(dir, "calibrate verify " + dir + "/fit --measured 36.23 --param diameter=0.03 --param height=0.03 "
                         "--param outlet=0.01 --param gap=0.01 --param fill_time=0.6 --param settle_max=1.5 --threads 2 "
                         "--set run.progress_interval=0 --out " + dir + "/v"),
            0)
      << read_text(dir + "/log.txt");
  const std::string v = read_text(dir + "/v/verification.txt");
  EXPECT_NE(v.find("verification: predicted 34.6"), std::string::npos) << v;
  EXPECT_NE(v.find("measured 36.23 deg"), std::string::npos) << v;
  EXPECT_TRUE(std::filesystem::exists(dir + "/v/verification/repose.csv"));
  EXPECT_NE(run_cli(dir, "calibrate fit " + dir + "/design.csv --factor x=0:1 --response y"), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("no column 'x'"), std::string::npos);
}

// A small real repose-angle test (a 30 mm chassis, 1 mm particles): the heap's angle rises with
// rolling friction over three values (measured on 2 threads: 0.0, 23.2 and 38.1 deg for 0.02,
// 0.15, 0.5; at 0.02 the spheres roll off the chassis).
TEST(Repose, AngleRisesWithRollingFriction) {
  const std::string dir = fresh_dir("dibble_repose");
  std::vector<double> angle;
  for (const char* mu : {"0.02", "0.15", "0.5"}) {
    ASSERT_EQ(run_cli(dir, std::string("calibrate repose --param diameter=0.03 --param height=0.03 --param outlet=0.01 "
                                       "--param gap=0.01 --param fill_time=0.6 --param settle_max=1.5 --threads 2 "
                                       "--set run.progress_interval=0 --set pairs.soil-soil.rolling_friction=") +
                               mu + " --set pairs.soil-steel.rolling_friction=" + mu + " --out " + dir + "/" + mu),
              0)
        << read_text(dir + "/log.txt");
    const std::string csv = read_text(dir + "/" + mu + "/repose.csv");
    const auto line = csv.substr(csv.find('\n') + 1);
    angle.push_back(std::stod(line.substr(line.find(',', line.find(',') + 1) + 1)));
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + mu + "/replicate0/repose.png"));
  }
  std::printf("repose angle: %.2f, %.2f, %.2f deg\n", angle[0], angle[1], angle[2]);
  EXPECT_LT(angle[0], angle[1]);
  EXPECT_LT(angle[1], angle[2]);
  EXPECT_GT(angle[2], 25.0);  // a real heap, not a few particles
  EXPECT_LT(angle[2], 60.0);
}

// The seed's lab relations: its measured phi = 15.64 deg gives K0 = 0.7304 (eq. 4) and
// nu = 0.4221 (eq. 3); G = E / (2 (1 + nu)) (eq. 2); a Coulomb fit through points on the seed's
// line tau = 20.46 kPa + sigma tan(15.64 deg) returns C and phi.
TEST(Lab, SeedRelationsAndCoulombFit) {
  const double k0 = lateral_pressure_coefficient(15.64);
  EXPECT_NEAR(k0, 1 - std::sin(15.64 * M_PI / 180), 1e-15);
  EXPECT_NEAR(k0, 0.73041, 1e-5);
  EXPECT_NEAR(poisson_from_k0(k0), 0.42210, 1e-5);  // the seed's soil Poisson ratio 0.42 (Table 2)
  EXPECT_NEAR(shear_modulus(2.84e6, 0.42), 1.0e6, 0.001e6);
  std::vector<double> s{100e3, 200e3, 300e3, 400e3}, t;
  for (double x : s) t.push_back(20.46e3 + x * std::tan(15.64 * M_PI / 180));
  const CoulombFit f = coulomb_fit(s, t);
  EXPECT_NEAR(f.cohesion, 20.46e3, 1e-6);
  EXPECT_NEAR(f.phi_deg, 15.64, 1e-10);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
}

// A design's cases run as a campaign of repose tests and their angles come back as a responses
// table that `calibrate fit` reads: two levels of rolling friction, the angle higher at the higher.
TEST(Repose, DesignCasesRunAsACampaign) {
  const std::string dir = fresh_dir("dibble_calibrate_run");
  ASSERT_EQ(run_cli(dir, "calibrate design --type factorial --levels 2 --factor pairs.soil-soil.rolling_friction=0.1:0.5 "
                         "--out " + dir),
            0);
  const std::string small = " --param diameter=0.03 --param height=0.03 --param outlet=0.01 --param gap=0.01 "
                            "--param fill_time=0.6 --param settle_max=1.5 --set run.progress_interval=0";
  ASSERT_EQ(run_cli(dir, "calibrate run " + dir + "/design.csv --jobs 2" + small + " --out " + dir + "/c"), 0)
      << read_text(dir + "/log.txt");
  const std::string table = read_text(dir + "/c/responses.csv");
  std::istringstream is(table);
  std::string head, r1, r2;
  std::getline(is, head), std::getline(is, r1), std::getline(is, r2);
  EXPECT_EQ(head, "run,pairs.soil-soil.rolling_friction,repose_angle_deg,replicates,spread_between_replicates_deg");
  auto angle = [](const std::string& row) { return std::stod(row.substr(row.find(',', row.find(',') + 1) + 1)); };
  EXPECT_EQ(r1.substr(0, 8), "001,0.1,");
  EXPECT_LT(angle(r1), angle(r2));
  hid_t f = H5Fopen((dir + "/c/responses.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);  // the same table as HDF5
  ASSERT_GE(f, 0);
  EXPECT_EQ(dims_of(f, "table"), (std::pair<hsize_t, hsize_t>{2, 5}));
  EXPECT_NEAR(read_doubles(f, "table")[6], 0.5, 1e-12);  // row 2: run, the rolling friction, ...
  H5Fclose(f);
  // Resumed: nothing runs again.
  ASSERT_EQ(run_cli(dir, "calibrate run " + dir + "/design.csv --jobs 2" + small + " --out " + dir + "/c"), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("2 cases, 2 done before, 0 to run"), std::string::npos);
}

// A small virtual direct-shear series (a 20 mm box, 1 mm particles, 10 and 20 kPa): the servo lid
// holds the normal stress (measured 9.9 and 19.8 kPa while shearing), the peak shear stress rises
// with it (5.4 and 7.1 kPa), and the Coulomb fit gives a friction angle in the range of granular
// soil (9.6 deg, C = 3.8 kPa on this small box: the peak at 10 kPa is still rising at the end of
// the 4 mm travel). Its samples pass the test's own checks (the positive control of ShearSample's
// crushed lattice): at 40 kPa the seed's soft soil already overlaps by 12.5 % of a radius on average,
// over the check's 10 %, so the series stays at 10 and 20 kPa (5.2 and 7.4 %).
TEST(Shear, PeakShearStressRisesWithNormalStress) {
  const std::string dir = fresh_dir("dibble_shear");
  ASSERT_EQ(run_cli(dir, "calibrate shear --threads 2 --param stresses=10e3,20e3 --param box=0.02 "
                         "--set run.progress_interval=0 --out " + dir + "/s"),
            0)
      << read_text(dir + "/log.txt");
  std::istringstream is(read_text(dir + "/s/shear.csv"));
  std::string line;
  std::getline(is, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(is, line)) {
    std::vector<double> r;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) r.push_back(std::stod(c));
    rows.push_back(r);
  }
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& r : rows) EXPECT_NEAR(r[1], r[0], 0.03 * r[0]);  // measured vs target normal stress
  EXPECT_GT(rows[1][2], rows[0][2] * 1.2);
  const CoulombFit f = coulomb_fit({rows[0][1], rows[1][1]}, {rows[0][2], rows[1][2]});
  EXPECT_GT(f.phi_deg, 5.0);
  EXPECT_LT(f.phi_deg, 45.0);
  EXPECT_NE(read_text(dir + "/log.txt").find("Coulomb fit (seed eq. 1): C = "), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir + "/s/shear.png"));
  // At these low stresses the sample passes its own checks (shear_sample; measured: 2.18 and 1.96
  // diameters above the plane, solid fraction 0.54 and 0.56, mean overlap 5.2 and 7.4 % of r).
  std::istringstream sample(read_text(dir + "/s/sample.csv"));
  std::getline(sample, line);
  int rows_read = 0;
  while (std::getline(sample, line)) {
    std::vector<double> r;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) r.push_back(std::stod(c));
    ASSERT_EQ(r.size(), 9u) << line;
    EXPECT_GE(r[3], 1.0) << line;   // diameters of soil above the shear plane
    EXPECT_LT(r[4], 0.74) << line;  // solid fraction
    EXPECT_GT(r[5], 0.0) << line;   // mean overlap / radius: the pressed sample touches ...
    EXPECT_LT(r[5], 0.10) << line;  // ... by less than the check's line
    EXPECT_GE(r[6], r[5]) << line;  // the largest overlap
    EXPECT_GT(r[7], 0.0) << line;   // contacts
    EXPECT_EQ(r[8], 0.0) << line;   // warnings
    ++rows_read;
  }
  EXPECT_EQ(rows_read, 2);
  EXPECT_EQ(read_text(dir + "/log.txt").find("warning at"), std::string::npos);

  // One normal stress (an experiment comparing its peak_shear_stress): the same packing and run as
  // the series' 10 kPa row, so the same peak to the last digit; no Coulomb line, and the shear
  // type reads the peak the loop compares from it.
  ASSERT_EQ(run_cli(dir, "calibrate shear --threads 2 --param stresses=10e3 --param box=0.02 "
                         "--set run.progress_interval=0 --out " + dir + "/one"),
            0)
      << read_text(dir + "/log.txt");
  std::istringstream one(read_text(dir + "/one/shear.csv"));
  std::getline(one, line);
  ASSERT_TRUE(std::getline(one, line));
  EXPECT_EQ(std::stod(line.substr(line.find(',', line.find(',') + 1) + 1)), rows[0][2]) << line;
  EXPECT_FALSE(std::getline(one, line));
  EXPECT_FALSE(std::filesystem::exists(dir + "/one/coulomb.csv"));
  EXPECT_NE(read_text(dir + "/one/coulomb.txt").find("one normal stress: a peak, no Coulomb line"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir + "/one/shear.png"));
  const auto& shear = *dibble::experiments::experiment_types().at("shear");
  const dibble::experiments::Experiment e{"shear-10kPa", "shear", "", {"test.stresses=10e3"}, {}, {}, nullptr};
  EXPECT_EQ(shear.model_scalar(e, "peak_shear_stress", dir + "/one"), rows[0][2]);
}

// A scenario override test.NAME=VALUE is the virtual test's parameter NAME (how a measurement
// file's conditions set a test's particle size or box): its checks are the --param ones.
TEST(ResponseSurface, TestPrefixedOverridesAreTheVirtualTestsParameters) {
  const std::string dir = fresh_dir("dibble_test_overrides");
  EXPECT_NE(run_cli(dir, "calibrate shear --set test.box=-0.03 --out " + dir + "/a"), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("--param box must be positive"), std::string::npos) << read_text(dir + "/log.txt");
  EXPECT_NE(run_cli(dir, "calibrate repose --set test.funnel=0.03 --out " + dir + "/b"), 0);
  EXPECT_NE(read_text(dir + "/log.txt").find("funnel"), std::string::npos) << read_text(dir + "/log.txt");
  EXPECT_NE(read_text(dir + "/log.txt").find("outlet"), std::string::npos) << read_text(dir + "/log.txt");  // what is allowed
}
