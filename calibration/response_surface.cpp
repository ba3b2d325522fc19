#include "response_surface.h"

#include <Eigen/Dense>
#include <boost/math/distributions/fisher_f.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace dibble::calibration {

double term_value(const Term& t, const std::vector<double>& x) {
  double v = 1;
  for (size_t i = 0; i < t.size(); ++i)
    for (int e = 0; e < t[i]; ++e) v *= x[i];
  return v;
}

namespace {

Eigen::MatrixXd model_matrix(const std::vector<std::vector<double>>& x, const std::vector<Term>& terms) {
  Eigen::MatrixXd X(x.size(), terms.size());
  for (size_t r = 0; r < x.size(); ++r)
    for (size_t k = 0; k < terms.size(); ++k) X(r, k) = term_value(terms[k], x[r]);
  return X;
}

double sse_of(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
  const Eigen::VectorXd b = X.colPivHouseholderQr().solve(y);
  return (y - X * b).squaredNorm();
}

double f_pvalue(double f, double d1, double d2) {
  if (!(f >= 0) || d1 <= 0 || d2 <= 0) return 1.0;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f_distribution<double>(d1, d2), f));
}

// Every term's "parents" (each exponent lowered) are in the set: then the model in actual units
// spans the same polynomials as in coded units.
bool closed(const std::vector<Term>& terms) {
  for (const auto& t : terms)
    for (size_t i = 0; i < t.size(); ++i)
      if (t[i] > 0) {
        Term p = t;
        --p[i];
        if (std::find(terms.begin(), terms.end(), p) == terms.end()) return false;
      }
  return true;
}

}  // namespace

std::vector<std::string> letters(size_t k) {
  std::vector<std::string> l;
  for (size_t i = 0; i < k; ++i) l.push_back(std::string(1, char('A' + i)));
  return l;
}

std::string term_name(const Term& t, const std::vector<std::string>& l) {
  std::string s;
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] > 0) s += l[i] + (t[i] > 1 ? "^" + std::to_string(t[i]) : "");
  return s.empty() ? "Intercept" : s;
}

std::vector<Term> linear_terms(size_t k) {
  std::vector<Term> t{Term(k, 0)};
  for (size_t i = 0; i < k; ++i) {
    Term x(k, 0);
    x[i] = 1;
    t.push_back(x);
  }
  return t;
}

std::vector<Term> quadratic_terms(size_t k) {
  std::vector<Term> t = linear_terms(k);
  for (size_t i = 0; i < k; ++i)
    for (size_t j = i + 1; j < k; ++j) {
      Term x(k, 0);
      x[i] = x[j] = 1;
      t.push_back(x);
    }
  for (size_t i = 0; i < k; ++i) {
    Term x(k, 0);
    x[i] = 2;
    t.push_back(x);
  }
  return t;
}

std::vector<Term> parse_terms(const std::string& list, size_t k) {
  std::vector<Term> out;
  std::istringstream is(list);
  for (std::string tok; std::getline(is, tok, ',');) {
    tok.erase(std::remove(tok.begin(), tok.end(), ' '), tok.end());
    if (tok.empty()) continue;
    Term t(k, 0);
    for (size_t p = 0; p < tok.size();) {
      const int f = tok[p] - 'A';
      if (f < 0 || f >= int(k)) throw std::invalid_argument("term '" + tok + "': '" + tok[p] + "' is not a factor letter A.." + char('A' + k - 1));
      ++p;
      int e = 1;
      if (p < tok.size() && tok[p] == '^') {
        ++p;
        if (p >= tok.size() || !std::isdigit(static_cast<unsigned char>(tok[p]))) throw std::invalid_argument("term '" + tok + "': ^ needs a power");
        e = tok[p++] - '0';
      } else if (p < tok.size() && std::isdigit(static_cast<unsigned char>(tok[p]))) {
        e = tok[p++] - '0';  // the seed's "A2B"
      }
      t[f] += e;
    }
    out.push_back(t);
  }
  return out;
}

std::vector<Term> seed_reduced_cubic() {
  std::vector<Term> t = quadratic_terms(4);
  for (const char* s : {"A2B", "A2C", "A2D", "AB2", "AC2", "B2C", "B2D", "BC2", "A2B2", "A2C2"})
    t.push_back(parse_terms(s, 4)[0]);
  return t;
}

double Fit::predict_coded(const std::vector<double>& x) const {
  double y = 0;
  for (size_t k = 0; k < terms.size(); ++k) y += coef[k] * term_value(terms[k], x);
  return y;
}

double Fit::predict_actual(const std::vector<double>& a) const {
  std::vector<double> x(a.size());
  for (size_t i = 0; i < a.size(); ++i) x[i] = factors[i].coded(a[i]);
  return predict_coded(x);
}

std::string Fit::equation_coded(int digits) const {
  std::ostringstream os;
  os.precision(digits);
  for (size_t k = 0; k < terms.size(); ++k) {
    const std::string n = term_name(terms[k], factor_letters);
    if (k == 0) os << "y = " << coef[k];
    else os << (coef[k] < 0 ? " - " : " + ") << std::fabs(coef[k]) << " " << n;
  }
  return os.str();
}

std::string Fit::anova_table() const {
  std::ostringstream os;
  char b[200];
  std::snprintf(b, sizeof b, "%-12s %12s %4s %12s %10s %10s\n", "Source", "SS", "DF", "MS", "F", "p");
  os << b;
  for (const auto& r : anova) {
    if (r.has_f)
      std::snprintf(b, sizeof b, "%-12s %12.5g %4.0f %12.5g %10.4g %10.4g\n", r.source.c_str(), r.ss, r.df, r.ms, r.f, r.p);
    else
      std::snprintf(b, sizeof b, "%-12s %12.5g %4.0f %12.5g\n", r.source.c_str(), r.ss, r.df, r.ms);
    os << b;
  }
  std::snprintf(b, sizeof b, "R2 %.4f  adjusted R2 %.4f  predicted R2 %.4f  CV %.2f %%  adequate precision %.3f  "
                "mean %.4g  sd %.4g  PRESS %.4g\n", r2, r2_adj, r2_pred, cv_percent, adeq_precision, mean, sd, press);
  os << b;
  return os.str();
}

std::vector<double> least_squares(const std::vector<std::vector<double>>& x, const std::vector<double>& yv,
                                  const std::vector<Term>& terms) {
  const Eigen::MatrixXd X = model_matrix(x, terms);
  const Eigen::Map<const Eigen::VectorXd> y(yv.data(), static_cast<long>(yv.size()));
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  qr.setThreshold(1e-10);
  if (qr.rank() < static_cast<long>(terms.size()) || !y.allFinite()) return std::vector<double>(terms.size(), NAN);
  const Eigen::VectorXd b = qr.solve(y);
  return {b.data(), b.data() + b.size()};
}

Fit fit_response(const std::vector<Factor>& factors, const std::vector<std::vector<double>>& x,
                 const std::vector<double>& yv, const std::vector<Term>& terms) {
  const size_t n = x.size(), p = terms.size();
  if (yv.size() != n) throw std::invalid_argument("response fit: " + std::to_string(n) + " runs but " + std::to_string(yv.size()) + " responses");
  Fit fit;
  fit.factors = factors;
  fit.factor_letters = letters(factors.size());
  fit.terms = terms;
  const Eigen::MatrixXd X = model_matrix(x, terms);
  const Eigen::Map<const Eigen::VectorXd> y(yv.data(), n);
  // Estimability: add the columns one at a time; a column that does not raise the rank is aliased.
  for (size_t k = 1; k <= p; ++k) {
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X.leftCols(k));
    qr.setThreshold(1e-10);
    if (qr.rank() < long(k))
      throw std::invalid_argument("response fit: term " + term_name(terms[k - 1], fit.factor_letters) +
                                  " is aliased with earlier terms in this design (not estimable)");
  }
  if (n <= p) throw std::invalid_argument("response fit: " + std::to_string(p) + " terms need more than " + std::to_string(n) + " runs");
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  const Eigen::VectorXd b = qr.solve(y);
  fit.coef.assign(b.data(), b.data() + p);
  const Eigen::VectorXd yhat = X * b, e = y - yhat;
  fit.mean = y.mean();
  const double sst = (y.array() - fit.mean).square().sum(), sse = e.squaredNorm();
  const double df_e = double(n - p), mse = sse / df_e;
  // Leverages: diagonal of X (X'X)^-1 X'.
  const Eigen::MatrixXd XtXi = (X.transpose() * X).inverse();
  const Eigen::VectorXd h = (X * XtXi * X.transpose()).diagonal();
  AnovaRow model{"Model", sst - sse, double(p - 1), 0, 0, 1, true};
  model.ms = model.ss / model.df, model.f = model.ms / mse, model.p = f_pvalue(model.f, model.df, df_e);
  fit.anova.push_back(model);
  for (size_t k = 1; k < p; ++k) {  // Type III: drop one term, keep the others
    Eigen::MatrixXd Xr(n, p - 1);
    for (size_t c = 0, j = 0; c < p; ++c)
      if (c != k) Xr.col(j++) = X.col(c);
    AnovaRow r{term_name(terms[k], fit.factor_letters), sse_of(Xr, y) - sse, 1, 0, 0, 1, true};
    r.ms = r.ss, r.f = r.ms / mse, r.p = f_pvalue(r.f, 1, df_e);
    fit.anova.push_back(r);
  }
  fit.anova.push_back({"Residual", sse, df_e, mse, 0, 1, false});
  // Pure error from replicated settings.
  std::map<std::vector<double>, std::vector<double>> groups;
  for (size_t r = 0; r < n; ++r) groups[x[r]].push_back(yv[r]);
  double ss_pe = 0, df_pe = 0;
  for (const auto& [pt, ys] : groups) {
    if (ys.size() < 2) continue;
    double m = 0;
    for (double v : ys) m += v;
    m /= ys.size();
    for (double v : ys) ss_pe += (v - m) * (v - m);
    df_pe += ys.size() - 1;
  }
  if (df_pe > 0) {
    const double df_lof = df_e - df_pe, ss_lof = sse - ss_pe;
    AnovaRow lof{"Lack of fit", ss_lof, df_lof, df_lof > 0 ? ss_lof / df_lof : 0, 0, 1, df_lof > 0 && ss_pe > 0};
    if (lof.has_f) lof.f = lof.ms / (ss_pe / df_pe), lof.p = f_pvalue(lof.f, df_lof, df_pe);
    fit.anova.push_back(lof);
    fit.anova.push_back({"Pure error", ss_pe, df_pe, ss_pe / df_pe, 0, 1, false});
  }
  fit.anova.push_back({"Cor total", sst, double(n - 1), sst / (n - 1), 0, 1, false});
  fit.r2 = 1 - sse / sst;
  fit.r2_adj = 1 - (sse / df_e) / (sst / (n - 1));
  // A run of leverage 1 is interpolated exactly: its residual says nothing (PRESS, the predicted R^2
  // and its diagnostics are then not available, NaN, as Design-Expert's "N/A").
  const auto saturated = [&](size_t r) { return h[r] > 1 - 1e-9; };
  for (size_t r = 0; r < n; ++r)
    fit.press += saturated(r) ? std::numeric_limits<double>::quiet_NaN() : std::pow(e[r] / (1 - h[r]), 2);
  fit.r2_pred = 1 - fit.press / sst;
  fit.sd = std::sqrt(mse);
  fit.cv_percent = 100 * fit.sd / fit.mean;
  fit.adeq_precision = (yhat.maxCoeff() - yhat.minCoeff()) / std::sqrt(double(p) * mse / n);
  for (size_t r = 0; r < n; ++r) {
    if (saturated(r)) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      fit.runs.push_back({yv[r], yhat[r], e[r], h[r], nan, nan, false});
      continue;
    }
    const double s2i = (df_e * mse - e[r] * e[r] / (1 - h[r])) / (df_e - 1);
    RunDiagnostics d{yv[r], yhat[r], e[r], h[r], e[r] / std::sqrt(s2i * (1 - h[r])),
                     e[r] * e[r] * h[r] / (double(p) * mse * std::pow(1 - h[r], 2)), false};
    d.flagged = std::fabs(d.student_ext) > 3.5 || d.cooks > 1.0;
    fit.runs.push_back(d);
  }
  if (closed(terms)) {
    std::vector<std::vector<double>> a(n);
    for (size_t r = 0; r < n; ++r)
      for (size_t i = 0; i < factors.size(); ++i) a[r].push_back(factors[i].actual(x[r][i]));
    const Eigen::MatrixXd A = model_matrix(a, terms);
    const Eigen::VectorXd ba = A.colPivHouseholderQr().solve(y);
    fit.coef_actual.assign(ba.data(), ba.data() + p);
  }
  return fit;
}

}  // namespace dibble::calibration
