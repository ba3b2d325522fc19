#include "timestep.h"

#include "bonds.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace dibble::dem {

TimeStepReport choose_time_step(const TimeStepPolicy& pol, const models::ContactModel& model,
                                const std::vector<double>& rmin) {
  TimeStepReport rep;
  const auto& mats = model.materials();
  rep.rayleigh = std::numeric_limits<double>::infinity();
  rep.contact_time = std::numeric_limits<double>::infinity();
  for (size_t a = 0; a < mats.size(); ++a) {
    if (rmin[a] <= 0) continue;
    rep.rayleigh = std::min(rep.rayleigh, models::rayleigh_time(mats[a], rmin[a]));
    for (size_t b = 0; b < mats.size(); ++b) {
      // Particle-particle (both used) and particle-wall (b may be a wall-only material).
      const double ma = mats[a].density * 4.0 / 3.0 * M_PI * rmin[a] * rmin[a] * rmin[a];
      const double e_eff = models::effective_youngs(mats[a], mats[b]);
      double m_eff = ma, r_eff = rmin[a];
      if (rmin[b] > 0) {
        const double mb = mats[b].density * 4.0 / 3.0 * M_PI * rmin[b] * rmin[b] * rmin[b];
        const double pp = models::hertz_contact_time(ma * mb / (ma + mb), rmin[a] * rmin[b] / (rmin[a] + rmin[b]),
                                                     e_eff, pol.impact_speed);
        rep.contact_time = std::min(rep.contact_time, pp);
      }
      rep.contact_time = std::min(rep.contact_time, models::hertz_contact_time(m_eff, r_eff, e_eff, pol.impact_speed));
    }
  }
  // Bonds: the stability bound of one bond (bond_omega2_bound); the sum over a particle's bonds is
  // checked when the bonds form, as only then is the number of bonds per particle known. Bonds form
  // at the first step with t + dt/2 >= bond_time (dem/bonds.cpp), so with bond_time > run_end they
  // never form in this run (a virtual repose test of a bonded soil: bond_time after its end) and
  // their stiffness must not shorten, or refuse, its step.
  for (size_t a = 0; a < mats.size(); ++a)
    for (size_t b = a; b < mats.size(); ++b) {
      const models::PairLaw* law = model.law(a, b);
      if (!law || !law->bond() || rmin[a] <= 0 || rmin[b] <= 0) continue;
      if (pol.run_end > 0 && law->bond()->formation_time() > pol.run_end) {
        ++rep.late_bonds;
        continue;
      }
      const size_t k = mats[a].density * std::pow(rmin[a], 3) <= mats[b].density * std::pow(rmin[b], 3) ? a : b;
      const double m = mats[k].density * 4.0 / 3.0 * M_PI * std::pow(rmin[k], 3);
      rep.bond_omega = std::max(rep.bond_omega, std::sqrt(bond_omega2_bound(law->bond()->stiffness(), m, rmin[k])));
    }
  // The settling step must be over before any bond forms (a bonded particle's stability bound is
  // checked at formation with the step then in use, and bonds are what the small dt is for).
  if (pol.settle_dt > 0)
    for (size_t a = 0; a < mats.size(); ++a)
      for (size_t b = a; b < mats.size(); ++b) {
        const models::PairLaw* law = model.law(a, b);
        if (!law || !law->bond() || rmin[a] <= 0 || rmin[b] <= 0) continue;
        const double tf = law->bond()->formation_time();
        if (pol.settle_until + pol.settle_dt > tf * (1 + 1e-12))
          throw std::invalid_argument("time.settle_until = " + std::to_string(pol.settle_until) + " s: the " +
                                      mats[a].name + "-" + mats[b].name + " bonds form at bond_time = " +
                                      std::to_string(tf) + " s; end the settling step at least one time.settle_dt (" +
                                      std::to_string(pol.settle_dt) + " s) before the bonds form");
      }
  if (!std::isfinite(rep.rayleigh)) rep.rayleigh = 0;
  // The automatic step: rayleigh_fraction of the Rayleigh time, shortened to min_steps_per_contact
  // steps of the Hertz contact at impact_speed where that is shorter (a soft soil: T_R grows as
  // G^-1/2, the Hertz duration only as E*^-2/5, so at G = 0.05 MPa 28 % of T_R left 4.3 steps per
  // contact and the automatic step was refused by its own check).
  rep.dt = pol.dt > 0 ? pol.dt : pol.rayleigh_fraction * rep.rayleigh;
  // (Not when the fraction asked for is itself over the Rayleigh limit: that request is refused.)
  const bool by_contact = pol.dt <= 0 && pol.rayleigh_fraction <= pol.max_rayleigh_fraction &&
                          std::isfinite(rep.contact_time) && rep.contact_time / rep.dt < pol.min_steps_per_contact;
  if (by_contact) rep.dt = rep.contact_time / pol.min_steps_per_contact;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "dt = %.4g s = %.1f %% of the Rayleigh time %.4g s (limit %.0f %%); Hertz contact time at "
                "%.3g m/s = %.4g s = %.1f steps (minimum %.0f)",
                rep.dt, 100 * rep.dt / rep.rayleigh, rep.rayleigh, 100 * pol.max_rayleigh_fraction,
                pol.impact_speed, rep.contact_time, rep.contact_time / rep.dt, pol.min_steps_per_contact);
  rep.message = buf;
  if (by_contact) {
    std::snprintf(buf, sizeof buf, " (automatic: %.0f %% of the Rayleigh time would leave fewer steps per contact)",
                  100 * pol.rayleigh_fraction);
    rep.message += buf;
  }
  if (rep.bond_omega > 0) {
    std::snprintf(buf, sizeof buf, "; one bond: omega_max dt = %.3g (limit %.2g for all of a particle's bonds, "
                  "checked when they form)", rep.bond_omega * rep.dt, pol.max_bond_omega_dt);
    rep.message += buf;
  }
  if (rep.late_bonds > 0) {
    std::snprintf(buf, sizeof buf, "; bonds not counted: they form after the run's end (t = %.4g s)", pol.run_end);
    rep.message += buf;
  }
  rep.settle_dt = pol.settle_dt;
  if (rep.settle_dt > 0) {  // the settling step: the same contact checks; bonds form after it
    std::snprintf(buf, sizeof buf, "; until t = %.4g s: dt = %.4g s = %.1f %% of the Rayleigh time, %.1f steps per contact",
                  pol.settle_until, rep.settle_dt, 100 * rep.settle_dt / rep.rayleigh, rep.contact_time / rep.settle_dt);
    rep.message += buf;
  }
  if (rep.rayleigh <= 0) return rep;  // no particles yet
  const auto contacts_ok = [&](double dt) {
    return dt <= pol.max_rayleigh_fraction * rep.rayleigh * (1 + 1e-12) &&
           rep.contact_time / dt >= pol.min_steps_per_contact * (1 - 1e-12);
  };
  rep.safe = contacts_ok(rep.dt) && rep.bond_omega * rep.dt <= pol.max_bond_omega_dt &&
             (rep.settle_dt <= 0 || contacts_ok(rep.settle_dt));
  if (!rep.safe && !pol.force)
    throw std::invalid_argument("unsafe time step: " + rep.message +
                                ". Reduce time.dt (or time.settle_dt), or set time.force = true to run anyway");
  return rep;
}

}  // namespace dibble::dem
