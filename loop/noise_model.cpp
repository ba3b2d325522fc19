#include "noise_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dibble::loop {

double gaussian(Rng& rng) {
  // Box-Muller: two uniforms give a standard normal (one of the pair is used: simple and exact).
  const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

double chi_square(Rng& rng, double nu) {
  if (!(nu > 0) || !std::isfinite(nu)) throw std::invalid_argument("chi_square: nu must be finite and > 0");
  // Gamma(a) by Marsaglia & Tsang (ACM TOMS 26, 2000), for a < 1 boosted: Gamma(a + 1) U^(1/a).
  const double a = 0.5 * nu, shape = a < 1 ? a + 1 : a;
  const double d = shape - 1.0 / 3.0, c = 1.0 / std::sqrt(9.0 * d);
  double g = 0;
  for (;;) {
    const double x = gaussian(rng), v = std::pow(1 + c * x, 3);
    if (v <= 0) continue;
    const double u = 1.0 - rng.uniform();
    if (std::log(u) < 0.5 * x * x + d - d * v + d * std::log(v)) {
      g = d * v;
      break;
    }
  }
  if (a < 1) g *= std::pow(1.0 - rng.uniform(), 1.0 / a);
  return 2 * g;
}

namespace {

Eigen::MatrixXd kernel(const Vec& t, const Vec& s, size_t b, size_t e, double tau) {
  const auto n = static_cast<Eigen::Index>(e - b);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double r = i == j ? 1.0 : tau > 0 ? std::exp(-std::fabs(t[b + i] - t[b + j]) / tau) : 0.0;
      c(i, j) = s[b + i] * s[b + j] * r;
    }
  return c;
}

// Cholesky factor of a positive semi-definite matrix: a relative jitter keeps a zero sigma (no
// model noise before the tool meets the soil) from making it singular.
Eigen::MatrixXd cholesky(Eigen::MatrixXd c) {
  const double scale = std::max(c.diagonal().maxCoeff(), 1e-300);
  c.diagonal().array() += 1e-10 * scale;
  Eigen::LLT<Eigen::MatrixXd> llt(c);
  if (llt.info() != Eigen::Success) throw std::runtime_error("noise model: covariance is not positive definite");
  return llt.matrixL();
}

}  // namespace

NoiseModel::NoiseModel(Vec t, Vec sigma_meas, Vec sigma_model, std::vector<NoiseBlock> blocks)
    : NoiseModel(t, Vec(t.size(), 0.0), std::move(sigma_meas), std::move(sigma_model), std::move(blocks)) {}

NoiseModel::NoiseModel(Vec t, Vec sigma_white, Vec sigma_meas, Vec sigma_model, std::vector<NoiseBlock> blocks)
    : t_(std::move(t)), sw_(std::move(sigma_white)), sm_(std::move(sigma_meas)), sn_(std::move(sigma_model)), blocks_(std::move(blocks)) {
  if (sw_.size() != t_.size() || sm_.size() != t_.size() || sn_.size() != t_.size()) throw std::invalid_argument("noise model: sizes differ");
  size_t next = 0;
  for (const auto& b : blocks_) {
    if (b.begin != next || b.end < b.begin || b.end > t_.size()) throw std::invalid_argument("noise model: blocks must tile the samples");
    next = b.end;
    for (size_t i = b.begin; i < b.end; ++i)
      if (!(sw_[i] * sw_[i] + sm_[i] * sm_[i] > 0) || !(sw_[i] >= 0) || !(sm_[i] >= 0) || !std::isfinite(sw_[i]) ||
          !std::isfinite(sm_[i]) || !(sn_[i] >= 0) || !std::isfinite(sn_[i]))
        throw std::invalid_argument("noise model: sample " + std::to_string(i) + " needs a measurement sigma > 0 and sigma_model >= 0, finite");
    Eigen::MatrixXd cm = kernel(t_, sm_, b.begin, b.end, b.tau_meas);
    lc_.push_back(cholesky(cm));
    for (size_t i = b.begin; i < b.end; ++i) cm(i - b.begin, i - b.begin) += sw_[i] * sw_[i];
    const Eigen::MatrixXd cn = kernel(t_, sn_, b.begin, b.end, b.tau_model);
    l_.push_back(cholesky(cm + cn));
    lm_.push_back(cholesky(cm));
    ln_.push_back(cholesky(cn));
  }
  if (next != t_.size()) throw std::invalid_argument("noise model: blocks must tile the samples");
}

double NoiseModel::model_noise_chi2() const {
  double s = 0;
  for (size_t k = 0; k < blocks_.size(); ++k) s += l_[k].triangularView<Eigen::Lower>().solve(ln_[k]).squaredNorm();
  return s;
}

NoiseModel NoiseModel::with_model_scaled(double f) const {
  Vec sn = sn_;
  for (double& x : sn) x *= f;
  NoiseModel m(t_, sw_, sm_, sn, blocks_);
  m.dof_m_ = dof_m_, m.dof_n_ = dof_n_;
  return m;
}

void NoiseModel::set_dof(Vec dof_meas, Vec dof_model) {
  for (const Vec* v : {&dof_meas, &dof_model}) {
    if (!v->empty() && v->size() != size()) throw std::invalid_argument("noise model: degrees of freedom per sample: sizes differ");
    for (double x : *v)
      if (!(x > 0)) throw std::invalid_argument("noise model: degrees of freedom must be > 0 (+inf: known)");
  }
  dof_m_ = std::move(dof_meas), dof_n_ = std::move(dof_model);
}

Vec NoiseModel::whiten(const Vec& r) const {
  Vec out(r.size(), 0.0);
  for (size_t k = 0; k < blocks_.size(); ++k) {
    const auto& b = blocks_[k];
    Eigen::VectorXd v(static_cast<Eigen::Index>(b.end - b.begin));
    for (size_t i = b.begin; i < b.end; ++i) v[static_cast<Eigen::Index>(i - b.begin)] = std::isfinite(r[i]) ? r[i] : 0.0;
    l_[k].triangularView<Eigen::Lower>().solveInPlace(v);
    for (size_t i = b.begin; i < b.end; ++i) out[i] = v[static_cast<Eigen::Index>(i - b.begin)];
  }
  return out;
}

double NoiseModel::chi2(const Vec& r) const {
  double s = 0;
  for (double x : whiten(r)) s += x * x;
  return s;
}

namespace {
Vec draw(const std::vector<NoiseBlock>& blocks, const std::vector<Eigen::MatrixXd>& l, size_t n, Rng& rng) {
  Vec out(n, 0.0);
  for (size_t k = 0; k < blocks.size(); ++k) {
    const auto& b = blocks[k];
    Eigen::VectorXd z(static_cast<Eigen::Index>(b.end - b.begin));
    for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = gaussian(rng);
    const Eigen::VectorXd x = l[k].triangularView<Eigen::Lower>() * z;
    for (size_t i = b.begin; i < b.end; ++i) out[i] = x[static_cast<Eigen::Index>(i - b.begin)];
  }
  return out;
}
}  // namespace

Vec NoiseModel::draw_meas(Rng& rng) const { return draw(blocks_, lm_, size(), rng); }
Vec NoiseModel::draw_model(Rng& rng) const { return draw(blocks_, ln_, size(), rng); }

Vec NoiseModel::draw_meas(Rng& rng, const Vec& scale) const {
  // The correlated part scaled, the white part (the instrument's, stated) as it is.
  Vec c = draw(blocks_, lc_, size(), rng);
  for (size_t i = 0; i < c.size(); ++i) c[i] = c[i] * scale[i] + sw_[i] * gaussian(rng);
  return c;
}

Vec NoiseModel::draw_model(Rng& rng, const Vec& scale) const {
  Vec n = draw(blocks_, ln_, size(), rng);
  for (size_t i = 0; i < n.size(); ++i) n[i] *= scale[i];
  return n;
}

double correlation_time(const Vec& t, const Vec& d) {
  double c0 = 0, c1 = 0;
  size_t n = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d[i])) continue;
    c0 += d[i] * d[i], ++n;
    if (i + 1 < d.size() && std::isfinite(d[i + 1])) c1 += d[i] * d[i + 1];
  }
  if (n < 3 || !(c0 > 0) || t.size() < 2) return 0.0;
  const double rho = std::min(c1 / c0, 0.99), dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  return rho > 0 && dt > 0 ? -dt / std::log(rho) : 0.0;
}

}  // namespace dibble::loop
