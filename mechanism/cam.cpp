#include "cam.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dibble::mechanism {

double wrap_angle(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return a - M_PI;
}

Cam::Cam(std::vector<CamPoint> table) : t_(std::move(table)) {
  if (t_.empty()) throw std::invalid_argument("cam table: empty");
  for (size_t k = 1; k < t_.size(); ++k)
    if (!(t_[k].psi > t_[k - 1].psi))
      throw std::invalid_argument("cam table: disc angles must increase (row " + std::to_string(k) + ")");
  if (t_.back().psi - t_.front().psi >= 2 * M_PI)
    throw std::invalid_argument("cam table: spans a full turn or more");
}

Cam Cam::standard() {
  const double d = M_PI / 180;
  return Cam({{-5 * d, 0}, {20 * d, 25 * d}, {50 * d, 25 * d}, {80 * d, 0}});
}

int Cam::segment(double psi, double& u, double& h) const {
  psi = wrap_angle(psi);
  for (size_t k = 0; k + 1 < t_.size(); ++k)
    if (psi >= t_[k].psi && psi < t_[k + 1].psi) {
      h = t_[k + 1].psi - t_[k].psi;
      u = (psi - t_[k].psi) / h;
      return static_cast<int>(k);
    }
  return -1;
}

double Cam::angle(double psi) const {
  double u, h;
  const int k = segment(psi, u, h);
  if (k < 0) return wrap_angle(psi) < t_.front().psi ? t_.front().angle : t_.back().angle;
  const double s = u * u * u * (10 - 15 * u + 6 * u * u);
  return t_[k].angle + (t_[k + 1].angle - t_[k].angle) * s;
}

double Cam::slope(double psi) const {
  double u, h;
  const int k = segment(psi, u, h);
  if (k < 0) return 0;
  const double ds = 30 * u * u * (1 - u) * (1 - u);
  return (t_[k + 1].angle - t_[k].angle) * ds / h;
}

double Cam::curvature(double psi) const {
  double u, h;
  const int k = segment(psi, u, h);
  if (k < 0) return 0;
  const double dds = 60 * u * (1 - u) * (1 - 2 * u);
  return (t_[k + 1].angle - t_[k].angle) * dds / (h * h);
}

}  // namespace dibble::mechanism
