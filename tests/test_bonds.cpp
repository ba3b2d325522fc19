// The parallel bond (EDEM "Hertz-Mindlin with bonding") against closed-form mechanics: bond force and
// moment laws, breaking instants, formation rules, a bonded cantilever against Euler-Bernoulli and
// energy conservation of an undamped bonded pair.
#include <gtest/gtest.h>

#include <set>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

#include "helpers.h"
#include "rng.h"

using namespace dibble;
using namespace dibble::testing;

namespace {

const double r = 1e-3;        // particle radius [m]
const double d0 = 2.2e-3;     // centre distance: a 0.2 mm gap, so no Hertz contact acts
const double rb = 1e-3;       // bonded-disc radius [m]
const double A = M_PI * rb * rb, J = 0.5 * M_PI * rb * rb * rb * rb;

std::vector<models::EffectChoice> bonded() {
  auto c = hm();
  c.push_back({models::Role::Bond, "parallel"});
  return c;
}

models::ParamValues params(double sn, double st, double sigma, double tau, double t_form = 0.0) {
  return {{"restitution", 0.5}, {"friction", 0.5},          {"bond_normal_stiffness", sn},
          {"bond_shear_stiffness", st}, {"bond_normal_strength", sigma}, {"bond_shear_strength", tau},
          {"bond_time", t_form}, {"bond_contact_radius", 1.5e-3},    {"bond_disc_radius", rb}};
}

const auto soil = material("soil", 2.84e6, 0.3, 1452);

// Two particles on the x axis; both driven kinematically (inverse mass and inertia 0) with the given
// velocities and spins, so the relative motion is known exactly.
std::unique_ptr<dem::System> driven_pair(const models::ParamValues& p, Vec3 v1, Vec3 w0 = Vec3::Zero(),
                                         Vec3 w1 = Vec3::Zero(), double dt = 1e-5) {
  auto sys = make_system(soil, bonded(), p, dt);
  auto& P = sys->particles();
  P.add(Vec3(0, 0, 0), Vec3::Zero(), r, 0, soil.density);
  P.add(Vec3(d0, 0, 0), v1, r, 0, soil.density);
  P.w[0] = w0;
  P.w[1] = w1;
  for (int i = 0; i < 2; ++i) P.inv_m[i] = 0, P.inv_i[i] = 0;
  return sys;
}

const dem::Particles& P(const dem::System& s) { return s.particles(); }

}  // namespace

// Axial stretch: F = S_n A delta, pulling the particles together.
TEST(Bonds, AxialStretchGivesSnTimesAreaTimesStretch) {
  const double sn = 1e9, v = 0.01;
  auto sys = driven_pair(params(sn, 1e9, 1e12, 1e12), Vec3(v, 0, 0));
  sys->prepare();
  ASSERT_EQ(sys->bonds().size(), 1u);
  for (int k = 0; k < 500; ++k) sys->step();
  const double stretch = P(*sys).x[1].x() - d0;
  EXPECT_NEAR(stretch, 500 * 1e-5 * v, 1e-15);
  EXPECT_NEAR(P(*sys).f[1].x(), -sn * A * stretch, 1e-9 * sn * A * stretch);
  EXPECT_NEAR(P(*sys).f[0].x(), sn * A * stretch, 1e-9 * sn * A * stretch);
  EXPECT_NEAR(P(*sys).f[1].y(), 0.0, 1e-12);
}

// Shear: F_t = S_t A delta_t, opposing the tangential displacement.
TEST(Bonds, ShearGivesStTimesAreaTimesDisplacement) {
  const double st = 7e8, v = 1e-3;
  auto sys = driven_pair(params(1e9, st, 1e12, 1e12), Vec3(0, v, 0));
  sys->prepare();
  for (int k = 0; k < 1000; ++k) sys->step();
  const double dy = P(*sys).x[1].y();  // 1e-5 m, 0.45 % of d0: the bond axis turns by 4.5 mrad
  const Vec3 n = (P(*sys).x[0] - P(*sys).x[1]).normalized();
  const Vec3 f1 = P(*sys).f[1];
  const Vec3 f_t = f1 - f1.dot(n) * n;
  EXPECT_NEAR(f_t.norm(), st * A * dy, 1e-3 * st * A * dy);
  EXPECT_LT(f_t.y(), 0.0);
}

// Tension breaks the bond when S_n delta = sigma_max, i.e. at t = sigma_max / (S_n v).
TEST(Bonds, BreaksInTensionWithinOneStepOfAnalyticalInstant) {
  const double sn = 1e9, sigma = 1e5, v = 0.01, dt = 1e-5;
  auto sys = driven_pair(params(sn, 1e9, sigma, 1e12), Vec3(v, 0, 0), Vec3::Zero(), Vec3::Zero(), dt);
  sys->prepare();
  const double t_break = sigma / (sn * v);
  while (sys->bonds().size() == 1 && sys->time() < 2 * t_break) sys->step();
  EXPECT_NEAR(sys->time(), t_break, 1.0001 * dt);
  ASSERT_EQ(sys->bonds().broken(), 1);
  const auto ev = sys->bonds().events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].mode, models::BondBreak::Tension);
  EXPECT_NEAR(ev[0].position.x(), 0.5 * P(*sys).x[1].x(), 1e-12);  // the middle of the gap
  EXPECT_EQ(P(*sys).f[1].norm(), 0.0);  // no force after breaking (no contact: a gap)
}

// Shear breaks it when S_t delta_t = tau_max.
TEST(Bonds, BreaksInShearWithinOneStepOfAnalyticalInstant) {
  const double st = 1e9, tau = 1e5, v = 0.01, dt = 1e-5;
  auto sys = driven_pair(params(1e9, st, 1e12, tau), Vec3(0, v, 0), Vec3::Zero(), Vec3::Zero(), dt);
  sys->prepare();
  const double t_break = tau / (st * v);
  while (sys->bonds().size() == 1 && sys->time() < 2 * t_break) sys->step();
  EXPECT_NEAR(sys->time(), t_break, 1.0001 * dt);
  ASSERT_EQ(sys->bonds().events().size(), 1u);
  EXPECT_EQ(sys->bonds().events()[0].mode, models::BondBreak::Shear);
}

// Bending: spins +w and -w about z (perpendicular to the bond) give no relative velocity at the bond
// centre, a relative rotation 2 w t and M_t = S_n (J/2) 2 w t. sigma = 2 M_t R_B / J = S_n R_B 2 w t,
// so the bond breaks at t = sigma_max / (2 S_n R_B w).
TEST(Bonds, BendingMomentAndItsShareOfTheNormalStress) {
  const double sn = 1e9, sigma = 1e5, w = 1.0, dt = 1e-5;
  auto sys = driven_pair(params(sn, 1e9, sigma, 1e12), Vec3::Zero(), Vec3(0, 0, w), Vec3(0, 0, -w), dt);
  sys->prepare();
  for (int k = 0; k < 1000; ++k) sys->step();
  const double theta = 2 * w * sys->time();
  EXPECT_NEAR(P(*sys).t[0].z(), -sn * 0.5 * J * theta, 1e-9 * sn * J * theta);
  EXPECT_NEAR(P(*sys).t[1].z(), sn * 0.5 * J * theta, 1e-9 * sn * J * theta);
  EXPECT_NEAR(P(*sys).f[0].norm(), 0.0, 1e-15);
  const double t_break = sigma / (2 * sn * rb * w);
  while (sys->bonds().size() == 1 && sys->time() < 2 * t_break) sys->step();
  EXPECT_NEAR(sys->time(), t_break, 1.0001 * dt);
  EXPECT_EQ(sys->bonds().events().at(0).mode, models::BondBreak::Tension);
}

// Torsion: relative spin about the bond axis gives M_n = S_t J w_rel t.
TEST(Bonds, TorsionMoment) {
  const double st = 5e8, w = 2.0;
  auto sys = driven_pair(params(1e9, st, 1e12, 1e12), Vec3::Zero(), Vec3::Zero(), Vec3(w, 0, 0));
  sys->prepare();
  for (int k = 0; k < 1000; ++k) sys->step();
  const double phi = w * sys->time();  // particle 1 turned by phi relative to 0; on 0: +S_t J phi
  EXPECT_NEAR(P(*sys).t[0].x(), st * J * phi, 1e-9 * st * J * phi);
  EXPECT_NEAR(P(*sys).t[1].x(), -st * J * phi, 1e-9 * st * J * phi);
}

// Bonds form at the formation time between pairs within R_c,i + R_c,j only; a broken bond never
// re-forms, even when the pair comes back together.
TEST(Bonds, FormOnlyAtFormationTimeWithinContactRadiusAndNeverReform) {
  const double t_form = 0.01;
  auto sys = make_system(soil, bonded(), params(1e9, 1e9, 1e5, 1e12, t_form), 1e-5);
  auto& p = sys->particles();
  p.add(Vec3(0, 0, 0), Vec3::Zero(), r, 0, soil.density);
  p.add(Vec3(d0, 0, 0), Vec3::Zero(), r, 0, soil.density);        // 2.2 mm: within 2 x 1.5 mm
  p.add(Vec3(0, 3.05e-3, 0), Vec3::Zero(), r, 0, soil.density);   // 3.05 mm: beyond
  p.add(Vec3(0, -2.99e-3, 0), Vec3::Zero(), r, 0, soil.density);  // 2.99 mm: within
  for (size_t i = 0; i < p.size(); ++i) p.inv_m[i] = 0, p.inv_i[i] = 0;
  sys->prepare();
  while (sys->time() < t_form - 1.5e-5) {
    sys->step();
    ASSERT_EQ(sys->bonds().size(), 0u) << "at t = " << sys->time();
  }
  sys->step();
  sys->step();
  ASSERT_EQ(sys->bonds().size(), 2u);
  EXPECT_EQ(sys->bonds().formed(), 2);
  std::vector<std::pair<int64_t, int64_t>> ids;
  for (size_t b = 0; b < 2; ++b) ids.push_back({sys->bonds().id_i[b], sys->bonds().id_j[b]});
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids[0], (std::pair<int64_t, int64_t>(0, 1)));
  EXPECT_EQ(ids[1], (std::pair<int64_t, int64_t>(0, 3)));
  // Pull particle 1 away until its bond breaks (S_n delta = 1e5 Pa at 0.1 mm), then push it back.
  const size_t s1 = std::find(p.id.begin(), p.id.end(), 1) - p.id.begin();
  p.v[s1] = Vec3(0.05, 0, 0);
  while (sys->bonds().broken() == 0) sys->step();
  // Push it back to 0.1 mm closer than where it bonded: well within the 3 mm bonding reach.
  auto slot1 = [&] { return size_t(std::find(p.id.begin(), p.id.end(), 1) - p.id.begin()); };
  p.v[slot1()] = Vec3(-0.05, 0, 0);
  const double broke_at = p.x[slot1()].x();
  while (p.x[slot1()].x() > d0 - 0.1e-3) sys->step();
  EXPECT_NEAR(broke_at, d0 + 1e5 / 1e9, 1e-6);  // it broke at sigma_max / S_n = 0.1 mm of stretch
  const size_t slot0 = size_t(std::find(p.id.begin(), p.id.end(), 0) - p.id.begin());
  EXPECT_LT((p.x[slot1()] - p.x[slot0]).norm(), 2 * 1.5e-3);
  for (int k = 0; k < 10; ++k) sys->step();
  EXPECT_EQ(sys->bonds().size(), 1u);
  EXPECT_EQ(sys->bonds().formed(), 2);
}

// A cantilever of 21 bonded particles (first one clamped), tip load P ramped up slowly, deflects as
// an Euler-Bernoulli beam: w = P L^3 / (3 E I) with the chain's effective bending stiffness
// E I = k_b L_b, k_b = S_n J / 2 the bond's bending stiffness and L_b the particle spacing.
TEST(Bonds, CantileverDeflectsLikeEulerBernoulli) {
  const int N = 20;
  const double lb = 2.02e-3, sn = 1e10, dt = 2e-6;
  auto sys = make_system(soil, bonded(), params(sn, 0.7 * sn, 1e15, 1e15), dt);
  auto& p = sys->particles();
  for (int k = 0; k <= N; ++k) p.add(Vec3(k * lb, 0, 0), Vec3::Zero(), r, 0, soil.density);
  p.inv_m[0] = p.inv_i[0] = 0;  // clamped
  const double L = N * lb, EI = sn * 0.5 * J * lb;
  const double w_tip = 0.01 * L;             // a small deflection
  const double load = 3 * EI * w_tip / (L * L * L);
  const double mu = p.m[0] / lb;
  const double period = 2 * M_PI / (1.875 * 1.875 * std::sqrt(EI / (mu * L * L * L * L)));
  const double ramp = 10 * period, hold = 4 * period;
  sys->prepare();
  ASSERT_EQ(sys->bonds().size(), size_t(N));
  auto tip = [&] { return size_t(std::find(p.id.begin(), p.id.end(), N) - p.id.begin()); };
  double sum = 0;
  long count = 0;
  while (sys->time() < ramp + hold) {
    p.f_ext[tip()] = Vec3(0, std::min(1.0, sys->time() / ramp) * load, 0);
    sys->step();
    if (sys->time() > ramp) sum += p.x[tip()].y(), ++count;
  }
  const double mean = sum / count;
  std::printf("cantilever: tip deflection %.6g m, Euler-Bernoulli %.6g m, ratio %.4f\n", mean, w_tip, mean / w_tip);
  EXPECT_NEAR(mean, w_tip, 0.03 * w_tip) << "tip deflection " << mean << " m vs Euler-Bernoulli " << w_tip;
  EXPECT_EQ(sys->bonds().size(), size_t(N));
}

// No energy gain: an undamped bonded pair (free particles, stretching, shearing, bending and twisting)
// keeps its amplitude and its total energy, kinetic + bond elastic, over 1e5 steps.
TEST(Bonds, UndampedPairKeepsAmplitudeAndEnergy) {
  const double sn = 1e9, st = 7e8, dt = 2e-6;
  auto sys = make_system(soil, bonded(), params(sn, st, 1e15, 1e15), dt);
  auto& p = sys->particles();
  p.add(Vec3(0, 0, 0), Vec3(-0.01, 0.002, 0), r, 0, soil.density);
  p.add(Vec3(d0, 0, 0), Vec3(0.01, -0.002, 0.001), r, 0, soil.density);
  p.w[0] = Vec3(3, 1, -2);
  p.w[1] = Vec3(-1, 2, 1);
  auto energy = [&] {
    const auto& b = sys->bonds();
    const double* s = b.state.data();
    const double kn = sn * A, kt = st * A, kr = st * J, kb = sn * 0.5 * J;
    const double e_bond = 0.5 * s[0] * s[0] / kn + 0.5 * (s[1] * s[1] + s[2] * s[2] + s[3] * s[3]) / kt +
                          0.5 * s[4] * s[4] / kr + 0.5 * (s[5] * s[5] + s[6] * s[6] + s[7] * s[7]) / kb;
    return sys->kinetic_energy() + e_bond;
  };
  sys->prepare();
  ASSERT_EQ(sys->bonds().size(), 1u);
  sys->step();
  const double e0 = energy();
  // Velocity Verlet conserves a shadow energy: the measured one fluctuates by O((omega dt)^2) (here
  // omega dt ~ 0.06) but must not drift. Compare window means at the start and the end.
  double amp_first = 0, amp_last = 0, e_first = 0, e_last = 0, e_min = e0, e_max = e0;
  const int steps = 100000, win = 5000;
  for (int k = 0; k < steps; ++k) {
    sys->step();
    const double stretch = std::fabs((p.x[0] - p.x[1]).norm() - d0);
    const double e = energy();
    if (k < win) amp_first = std::max(amp_first, stretch), e_first += e / win;
    if (k >= steps - win) amp_last = std::max(amp_last, stretch), e_last += e / win;
    e_min = std::min(e_min, e), e_max = std::max(e_max, e);
  }
  ASSERT_EQ(sys->bonds().size(), 1u);
  std::printf("bonded pair: energy range %.3g, drift %.3g (relative)\n", (e_max - e_min) / e0, (e_last - e_first) / e0);
  EXPECT_NEAR(amp_last, amp_first, 0.01 * amp_first);
  EXPECT_LT((e_max - e_min) / e0, 3e-3) << "energy range " << e_min << " .. " << e_max;
  EXPECT_LT(std::fabs(e_last - e_first) / e0, 1e-4) << "drift " << e_first << " -> " << e_last;
}

// Bonds are kept by id: forced neighbour rebuilds (re-sorting the slots) do not change the physics.
TEST(Bonds, SurviveRebuildsAndResorting) {
  auto run = [&](bool rebuild_every_step) {
    auto sys = make_system(soil, bonded(), params(1e9, 7e8, 2e5, 2e5), 5e-6, Vec3(0, 0, -9.81));
    sys->walls().push_back(floor_wall());
    auto& p = sys->particles();
    // A 6 x 6 x 6 block, reversed id order vs space so sorting permutes everything.
    for (int k = 215; k >= 0; --k)
      p.add(Vec3(0.002 * (k % 6), 0.002 * ((k / 6) % 6), 0.0011 + 0.002 * (k / 36)),
            Vec3(0, 0, -0.05 * (k % 3)), r, 0, soil.density);
    sys->prepare();
    for (int s = 0; s < 3000; ++s) {
      if (rebuild_every_step) sys->invalidate();
      sys->step();
    }
    std::vector<Vec3> x(p.size());
    for (size_t k = 0; k < p.size(); ++k) x[p.id[k]] = p.x[k];
    return std::make_pair(x, sys->bonds().size());
  };
  const auto a = run(false), b = run(true);
  EXPECT_GT(a.second, 500u);
  EXPECT_EQ(a.second, b.second);
  double dmax = 0;
  for (size_t k = 0; k < a.first.size(); ++k) dmax = std::max(dmax, (a.first[k] - b.first[k]).norm());
  EXPECT_LT(dmax, 1e-9);
}

// The bond list's bookkeeping against a plain reference: after the particles are permuted and a
// random tenth of the bonds break, the list holds exactly the surviving (id_i, id_j) pairs, each
// with the state it had, in the order std::sort on (slot i, slot j) gives, with the slots those
// ids now have (the list sorts by counting and compacts by blocks: both must give this order).
TEST(Bonds, RemapAndRemovalKeepEveryBondsStateInSlotOrder) {
  auto sys = make_system(soil, bonded(), params(1e9, 7e8, 1e12, 1e12), 5e-6, Vec3(0, 0, -9.81));
  auto& p = sys->particles();
  Rng rng(7);
  for (int k = 0; k < 216; ++k)
    p.add(Vec3(0.002 * (k % 6) + 1e-4 * rng.uniform(), 0.002 * ((k / 6) % 6) + 1e-4 * rng.uniform(),
               0.0011 + 0.002 * (k / 36)),
          Vec3(0, 0, -0.05 * rng.uniform()), r, 0, soil.density);
  sys->prepare();
  for (int s = 0; s < 200; ++s) sys->step();  // states become non-zero and differ
  auto& bl = sys->bonds();
  ASSERT_GT(bl.size(), 400u);
  using Key = std::pair<int64_t, int64_t>;
  auto states = [&] {
    std::map<Key, std::vector<double>> m;
    for (size_t b = 0; b < bl.size(); ++b)
      m[{bl.id_i[b], bl.id_j[b]}] = std::vector<double>(bl.state.begin() + b * bl.stride(),
                                                        bl.state.begin() + (b + 1) * bl.stride());
    return m;
  };
  auto expect_in_slot_order = [&](const std::map<Key, std::vector<double>>& want) {
    ASSERT_EQ(bl.size(), want.size());
    std::vector<std::pair<uint32_t, uint32_t>> slots;
    for (size_t b = 0; b < bl.size(); ++b) {
      EXPECT_EQ(p.id[bl.si[b]], bl.id_i[b]);
      EXPECT_EQ(p.id[bl.sj[b]], bl.id_j[b]);
      const auto it = want.find({bl.id_i[b], bl.id_j[b]});
      ASSERT_NE(it, want.end());
      EXPECT_TRUE(std::equal(it->second.begin(), it->second.end(), bl.state.begin() + b * bl.stride()));
      slots.push_back({bl.si[b], bl.sj[b]});
    }
    auto sorted = slots;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(slots, sorted);
  };
  const auto before = states();
  // A rebuild's re-sort first (a few particles move, the slots between shift by one: only the
  // bonds that change place are rewritten), then a full shuffle.
  std::vector<uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::rotate(order.begin() + 20, order.begin() + 21, order.begin() + 90);
  std::rotate(order.begin() + 150, order.begin() + 200, order.begin() + 201);
  p.permute(order);
  bl.remap(p);
  expect_in_slot_order(before);
  std::iota(order.begin(), order.end(), 0u);
  for (size_t k = order.size() - 1; k > 0; --k) std::swap(order[k], order[size_t(rng.uniform() * (k + 1)) % (k + 1)]);
  p.permute(order);
  bl.remap(p);
  expect_in_slot_order(before);
  auto survivors = before;
  for (size_t b = 0; b < bl.size(); ++b)
    if (rng.uniform() < 0.1 || b == 0 || b + 1 == bl.size()) {  // the ends too: the runs' edge cases
      bl.breaking[b] = static_cast<uint8_t>(models::BondBreak::Tension);
      survivors.erase({bl.id_i[b], bl.id_j[b]});
    }
  ASSERT_LT(survivors.size(), before.size());
  bl.remove_broken(p, sys->time());
  expect_in_slot_order(survivors);
  EXPECT_EQ(bl.broken(), static_cast<long>(before.size() - survivors.size()));
}

// The bond stability bound: it exceeds the exact highest frequency of a bonded pair (axial mode
// sqrt(2 k_n / m)), and a bonded block is refused at an unstable step but runs stably (energy does not
// grow) at the step the error message suggests.
TEST(Bonds, TimeStepBoundIsSafeAndEnforcedWhenBondsForm) {
  const double sn = 1e10, st = 7e9;
  const double m = soil.density * 4.0 / 3.0 * M_PI * r * r * r;
  const models::BondStiffness k{sn * A, st * A, sn * 0.5 * J, st * J};
  EXPECT_GT(std::sqrt(dem::bond_omega2_bound(k, m, r)), std::sqrt(2 * k.normal / m));
  auto block = [&](double dt, bool force = false) {
    auto sys = make_system(soil, bonded(), params(sn, st, 1e15, 1e15), dt, Vec3::Zero(), rigid(), 1, force);
    auto& p = sys->particles();
    dem::Rng rng(7);
    for (int k = 0; k < 125; ++k)
      p.add(Vec3(0.002 * (k % 5), 0.002 * ((k / 5) % 5), 0.002 * (k / 25)),
            Vec3(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01)), r, 0, soil.density);
    return sys;
  };
  auto unsafe = block(1e-5);
  std::string msg;
  try {
    unsafe->prepare();
  } catch (const std::invalid_argument& e) {
    msg = e.what();
  }
  ASSERT_NE(msg.find("unsafe time step for the bonds formed at t = 0 s: a particle with 18 bonds"), std::string::npos) << msg;
  const double dt_ok = std::stod(msg.substr(msg.find("time.dt <= ") + 11));
  // The bound is conservative but close: this block, forced at a step where the bound says 3.0, blows
  // up (measured: stable at 2.5, unstable from 3.0 on; the true highest frequency is 0.7-0.8 of the bound).
  auto forced = block(dt_ok * 3.0 / 1.5, true);
  forced->prepare();
  const double e_forced = forced->kinetic_energy();
  double e_forced_max = e_forced;
  for (int s = 0; s < 4000 && forced->lost() == 0; ++s)
    forced->step(), e_forced_max = std::max(e_forced_max, forced->kinetic_energy());
  EXPECT_GT(e_forced_max, 100 * e_forced);
  auto safe = block(dt_ok);
  safe->prepare();
  const double e0 = safe->kinetic_energy();
  double e_max = e0;
  for (int s = 0; s < 20000; ++s) safe->step(), e_max = std::max(e_max, safe->kinetic_energy());
  EXPECT_LE(e_max, 1.02 * e0) << "kinetic energy grew: unstable";
}

// The threads' share of the bonds: each thread takes the bonds whose i (the lower id) lies in its
// block and writes a j in another block, before or after its own, into its spill buffer, which the
// owner adds. Ids shuffled against space put many a bond's j in a slot before its i (and across the
// blocks' border both ways); the loads of 200 bonded steps on 2 and 3 threads are one thread's to
// round-off. (Losing the spill below a block, or adding a thread's buffer over its own block, moves
// them by the force of a bond, orders of magnitude more.)
TEST(Bonds, ThreadsGiveOneThreadsLoadsWithPartnersInEveryBlock) {
  std::vector<int> order(512);
  std::iota(order.begin(), order.end(), 0);
  Rng rng(11);
  for (size_t k = order.size() - 1; k > 0; --k) std::swap(order[k], order[rng.next() % (k + 1)]);
  auto run = [&](int threads) {
    // (A domain about the lattice: its cells, and so the slots' order, follow space.)
    auto sys = make_system(soil, bonded(), params(1e9, 7e8, 1e9, 1e9), 5e-6, Vec3(0, 0, -9.81), rigid(), threads,
                           false, 0.03);
    sys->walls().push_back(floor_wall());
    auto& p = sys->particles();
    for (int k : order) {  // an 8 x 8 x 8 lattice at 2.1 mm, each sphere moving its own way
      const Vec3 x(0.0021 * (k % 8), 0.0021 * ((k / 8) % 8), 0.0012 + 0.0021 * (k / 64));
      p.add(x, Vec3(0.05 * std::sin(k), 0.05 * std::cos(3.0 * k), -0.1), r, 0, soil.density);
      p.w.back() = Vec3(20.0 * std::cos(k), 0, 20.0 * std::sin(2.0 * k));
    }
    sys->prepare();
    for (int s = 0; s < 200; ++s) sys->step();
    size_t before = 0;  // bonds whose j sits in a slot before their i
    for (size_t b = 0; b < sys->bonds().size(); ++b) before += sys->bonds().sj[b] < sys->bonds().si[b];
    std::vector<Vec3> f(p.size()), t(p.size());
    for (size_t k = 0; k < p.size(); ++k) f[p.id[k]] = p.f[k], t[p.id[k]] = p.t[k];
    return std::make_tuple(f, t, before, sys->bonds().size());
  };
  const auto [f1, t1, before1, nb1] = run(1);
  ASSERT_GT(nb1, 1000u);
  EXPECT_GT(before1, nb1 / 4) << "too few bonds with j before i to hold the spill below a block";
  double fmax = 0, tmax = 0;
  for (size_t k = 0; k < f1.size(); ++k) fmax = std::max(fmax, f1[k].norm()), tmax = std::max(tmax, t1[k].norm());
  for (int threads : {2, 3}) {
    const auto [f, t, before, nb] = run(threads);
    ASSERT_EQ(nb, nb1) << threads << " threads";
    double df = 0, dt = 0;
    for (size_t k = 0; k < f.size(); ++k) df = std::max(df, (f[k] - f1[k]).norm()), dt = std::max(dt, (t[k] - t1[k]).norm());
    EXPECT_LT(df, 1e-9 * fmax) << threads << " threads";
    EXPECT_LT(dt, 1e-9 * tmax) << threads << " threads";
    std::printf("%d threads: %zu bonds (%zu with j before i), largest force difference %.3g of the largest force, torque %.3g\n",
                threads, nb, before, df / fmax, dt / tmax);
  }
}

// A weakly bonded 7 x 7 x 7 block thrown at the floor: the impact breaks some of its bonds.
std::unique_ptr<dem::System> dropped_block(int threads) {
  auto sys = make_system(soil, bonded(), params(1e9, 7e8, 3e3, 3e3), 5e-6, Vec3(0, 0, -9.81), rigid(), threads);
  sys->walls().push_back(floor_wall());
  auto& p = sys->particles();
  for (int k = 0; k < 343; ++k)
    p.add(Vec3(0.002 * (k % 7), 0.002 * ((k / 7) % 7), 0.004 + 0.002 * (k / 49)), Vec3(0.02 * (k % 2), 0, -0.3), r, 0,
          soil.density);
  sys->prepare();
  return sys;
}

// Bonded runs are deterministic: two runs with 2 threads are bitwise identical, and 1 vs 2 threads
// agree to round-off (the force sums only change order).
TEST(Bonds, DeterministicForAThreadCount) {
  auto run = [&](int threads) {
    auto sys = dropped_block(threads);
    auto& p = sys->particles();
    for (int s = 0; s < 6000; ++s) sys->step();
    std::vector<Vec3> x(p.size());
    for (size_t k = 0; k < p.size(); ++k) x[p.id[k]] = p.x[k];
    return std::make_pair(x, sys->bonds().broken());
  };
  const auto a = run(2), b = run(2), c = run(1);
  EXPECT_GT(a.second, 0);  // the impact breaks some bonds
  EXPECT_EQ(a.second, b.second);
  for (size_t k = 0; k < a.first.size(); ++k) ASSERT_EQ(a.first[k], b.first[k]) << "particle " << k;
  double dmax = 0;
  for (size_t k = 0; k < a.first.size(); ++k) dmax = std::max(dmax, (a.first[k] - c.first[k]).norm());
  std::printf("bonded block: %ld broken; 1 vs 2 threads max position difference %.3g m\n", a.second, dmax);
  EXPECT_LT(dmax, 1e-6);
}

// Broken bonds stay in the list, retired, until the next rebuild (BondList::retire): the run is the
// one that compacts after every step (bonds() compacts whenever someone looks), bit for bit, with the
// same break events, on 1 and 2 threads; and retired bonds did wait in the list between rebuilds.
TEST(Bonds, RetiredBondsUntilTheRebuildGiveTheRunThatRemovesThemAtOnce) {
  auto run = [&](int threads, bool look_every_step) {
    auto sys = dropped_block(threads);
    auto& p = sys->particles();
    size_t waited = 0;  // steps that ended with retired bonds in the list
    std::vector<dem::BrokenBond> events;
    for (int s = 0; s < 6000; ++s) {
      sys->step();
      waited += sys->bonds_retired() > 0;
      if (look_every_step) sys->bonds();
      for (const auto& e : sys->take_bond_events()) events.push_back(e);
    }
    std::vector<Vec3> x(p.size());
    for (size_t k = 0; k < p.size(); ++k) x[p.id[k]] = p.x[k];
    // Each bond breaks once and is gone: intact + broken = formed (none lost here).
    EXPECT_EQ(sys->bonds().size() + events.size(), static_cast<size_t>(sys->bonds().formed()));
    std::set<std::pair<int64_t, int64_t>> pairs;
    for (const auto& e : events) EXPECT_TRUE(pairs.insert({e.id_i, e.id_j}).second) << "broke twice";
    return std::make_tuple(x, events, sys->bonds().size(), waited);
  };
  for (int threads : {1, 2}) {
    SCOPED_TRACE(std::to_string(threads) + " thread(s)");
    const auto [xa, ea, na, wa] = run(threads, true);
    const auto [xb, eb, nb, wb] = run(threads, false);
    EXPECT_GT(ea.size(), 20u);  // the impact breaks bonds
    EXPECT_GT(wb, 5u);          // and they waited for a rebuild
    EXPECT_EQ(na, nb);
    ASSERT_EQ(ea.size(), eb.size());
    for (size_t k = 0; k < ea.size(); ++k) {
      EXPECT_EQ(ea[k].time, eb[k].time) << k;
      EXPECT_EQ(ea[k].id_i, eb[k].id_i) << k;
      EXPECT_EQ(ea[k].id_j, eb[k].id_j) << k;
      EXPECT_EQ(ea[k].position, eb[k].position) << k;
    }
    for (size_t k = 0; k < xa.size(); ++k) ASSERT_EQ(xa[k], xb[k]) << "particle " << k;
  }
}
