#pragma once
// Small builders for tests: a System with one or two materials and one pair law, no scenario file.
#include <cmath>
#include <memory>

#include "contact_law.h"
#include "system.h"

namespace dibble::testing {

inline models::Material material(const char* name, double E, double nu, double rho) {
  models::Material m;
  m.name = name;
  m.youngs_modulus = E;
  m.poisson = nu;
  m.density = rho;
  return models::complete_material(m);
}

// A practically rigid wall material (E = 1e30 Pa): E* is then the sphere's E/(1 - nu^2).
inline models::Material rigid() { return material("rigid", 1e30, 0.3, 1e4); }

inline std::vector<models::EffectChoice> hm(const char* rolling = "none") {
  return {{models::Role::Normal, "hertz"}, {models::Role::Tangential, "mindlin"}, {models::Role::Rolling, rolling}};
}

// Material 0 = particles, material 1 = walls (rigid unless given); the same law for every pair.
inline std::unique_ptr<dem::System> make_system(const models::Material& m, const std::vector<models::EffectChoice>& law,
                                                const models::ParamValues& values, double dt,
                                                Vec3 gravity = Vec3::Zero(), models::Material wall = rigid(),
                                                int threads = 1, bool force_time_step = false,
                                                double half_domain = 10) {
  models::ContactModel cm;
  cm.set_materials({m, wall});
  auto pp = std::make_shared<models::PairLaw>(m, m, law, values);
  auto pw = std::make_shared<models::PairLaw>(m, wall, law, values);
  auto ww = std::make_shared<models::PairLaw>(wall, wall, std::vector<models::EffectChoice>{}, models::ParamValues{});
  cm.set_pair(0, 0, pp);
  cm.set_pair(0, 1, pw);
  cm.set_pair(1, 1, ww);
  dem::SolverSettings s;
  s.dt = dt;
  s.gravity = gravity;
  s.domain_lo = Vec3::Constant(-half_domain);
  s.domain_hi = Vec3::Constant(half_domain);
  s.threads = threads;
  s.force_time_step = force_time_step;
  return std::make_unique<dem::System>(s, std::move(cm));
}

inline dem::PlaneWall floor_wall(double z = 0) {
  dem::PlaneWall w;
  w.name = "floor";
  w.point = Vec3(0, 0, z);
  w.normal = Vec3::UnitZ();
  w.material = 1;
  return w;
}

// Hertz theory for an elastic impact at relative speed v (Johnson 1985, sect. 11.4):
inline double hertz_max_overlap(double m_eff, double r_eff, double e_eff, double v) {
  return std::pow(15.0 * m_eff * v * v / (16.0 * e_eff * std::sqrt(r_eff)), 0.4);
}
inline double hertz_force(double r_eff, double e_eff, double delta) {
  return 4.0 / 3.0 * e_eff * std::sqrt(r_eff) * std::pow(delta, 1.5);
}

}  // namespace dibble::testing
