// The run-time stability bound of the contact network (System::contact_omega_dt): it bounds the
// true highest frequency of two pressed spheres from above, and not by much.
#include <gtest/gtest.h>

#include "helpers.h"

using namespace dibble;
using namespace dibble::testing;

TEST(Stability, ContactBoundCoversTheHighestFrequency) {
  const auto m = material("soil", 2.84e6, 0.42, 1452);
  const double r = 1e-3, delta = 1e-4, dt = 1e-5;
  auto sys = make_system(m, hm(), {{"restitution", 0.45}, {"friction", 0.5}}, dt);
  sys->particles().add(Vec3(0, 0, 0), Vec3::Zero(), r, 0, m.density);
  sys->particles().add(Vec3(2 * r - delta, 0, 0), Vec3::Zero(), r, 0, m.density);
  sys->prepare();
  const double mass = sys->particles().m[0], I = 0.4 * mass * r * r, R = 0.5 * r;
  const double kn = 2 * models::effective_youngs(m, m) * std::sqrt(R * delta);
  const double kt = 8 * models::effective_shear(m, m) * std::sqrt(R * delta);
  // Exact modes of the pair: normal 2 kn / m; the tangential spring at lever arms r with the
  // spheres rolling against each other: k_t (1/m_red + r^2/I_i + r^2/I_j) with m_red = m/2.
  const double w_normal = std::sqrt(2 * kn / mass);
  const double w_twist = std::sqrt(kt * (2 / mass + 2 * r * r / I));
  const double bound = sys->contact_omega_dt() / dt;
  EXPECT_GE(bound, std::max(w_normal, w_twist));
  EXPECT_LE(bound, 2.0 * std::max(w_normal, w_twist));
  std::printf("pair: omega normal %.4g, twist %.4g, bound %.4g 1/s\n", w_normal, w_twist, bound);
}
