// `dibble mechanism`: the planter mechanism alone (no soil): body poses, joint angles, drive
// torque, draft, jaw loads and powers over time into an HDF5 file, with a summary.
#include <chrono>
#include "atomic_file.h"
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "duration.h"
#include "h5_writer.h"
#include "scenario.h"

namespace dibble::app {

static std::string describe(const MechanismSpec& m) {
  const auto& p = m.planter;
  std::ostringstream os;
  os << "planter: R = " << p.drive.radius << " m, omega = " << p.drive.omega << " rad/s, v = " << p.drive.speed
     << " m/s, lambda = " << p.drive.lambda << ", Z = " << p.cups << ", jaws "
     << (p.mode == mechanism::JawMode::Compliant ? "compliant (k = " + std::to_string(p.spring_stiffness) +
                                                        " N m/rad, preload " + std::to_string(p.spring_preload) + " N m)"
                                                  : std::string("prescribed"))
     << "\n  masses: frame " << p.frame.mass << " kg, disc " << p.disc.mass << " kg, cup " << p.cup.mass << " kg, jaw "
     << p.jaw.mass << " kg\n  effects:";
  if (m.effects.empty()) os << " none";
  for (const auto& e : m.effects)
    os << " " << e << " (" << (e == "spindle_friction" ? p.spindle_friction : p.hinge_friction) << " N m)";
  os << "\n  cam [phase deg -> opening deg]:";
  for (const auto& c : p.cam.table()) os << " " << c.psi * 180 / M_PI << "->" << c.angle * 180 / M_PI;
  os << "\n";
  return os.str();
}

int cmd_mechanism(const MechanismOptions& o) {
  Scenario sc = load_scenario(o.scenario, o.overrides);
  if (!sc.mechanism) throw std::invalid_argument(sc.source + ": the scenario has no [mechanism] section");
  const MechanismSpec& ms = *sc.mechanism;
  mechanism::Planter planter(ms.planter);
  std::filesystem::create_directories(o.out);
  const std::string h5 = o.out + "/" + sc.output;
  for (const auto& n : sc.notes) std::cout << n << "\n";
  std::cout << "dibble mechanism: " << sc.name << " (" << sc.source << ")\n" << describe(ms) << "results: " << h5 << "\n";
  dem::H5Writer out(h5, sc.text, describe(ms), 1);
  const int Z = ms.planter.cups, n = planter.links();
  const std::vector<std::string> cols = planter.record_columns();
  const std::vector<std::string> body_cols{"x [m]", "y [m]", "z [m]", "qw", "qx", "qy", "qz", "vx [m/s]", "vy [m/s]",
                                           "vz [m/s]", "wx [rad/s]", "wy [rad/s]", "wz [rad/s]"};
  double peak_torque = 0, energy = 0, max_open = 0, min_tip = 1e300, peak_hinge = 0;
  double next_out = 0;
  const long steps = static_cast<long>(std::llround(ms.end_time / ms.dt));
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  for (long s = 0; s <= steps; ++s) {
    const mechanism::PlanterLoads& L = planter.loads();
    if (planter.time() + 1e-12 >= next_out || s == steps) {
      next_out += ms.output_interval;
      const double t = planter.time();
      out.append_row("mechanism", cols, t, planter.record_row());
      for (int l = 0; l < n; ++l) {
        const Vec3 x = planter.body_position(l), v = planter.com_velocity(l), w = planter.angular_velocity(l);
        const mechanism::Quat q = planter.body_orientation(l);
        out.append_row("body_" + planter.link_name(l), body_cols, t,
                       {x.x(), x.y(), x.z(), q.w(), q.x(), q.y(), q.z(), v.x(), v.y(), v.z(), w.x(), w.y(), w.z()});
      }
      out.flush();
    }
    peak_torque = std::max(peak_torque, std::fabs(L.drive_torque));
    for (int k = 0; k < Z; ++k) {
      min_tip = std::min(min_tip, planter.tip(k).z());
      for (int side : {+1, -1}) max_open = std::max(max_open, planter.jaw_angle(k, side));
    }
    for (const Vec3& f : L.hinge_force) peak_hinge = std::max(peak_hinge, f.norm());
    if (s == steps) break;
    energy += L.drive_power * ms.dt;
    planter.step(ms.dt);
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_print).count() > 2.0) {
      last_print = now;
      const double el = std::chrono::duration<double>(now - t0).count();
      std::cout << "step " << s << "/" << steps << "  t = " << planter.time() << " s  ETA "
                << format_duration(el / double(s + 1) * double(steps - s)) << "\n";
    }
  }
  std::ostringstream sum;
  sum << "mechanism run finished at t = " << planter.time() << " s (" << steps << " steps of " << ms.dt << " s)\n"
      << "peak |drive torque| " << peak_torque << " N m, drive work " << energy << " J, mean drive power "
      << energy / std::max(planter.time(), 1e-300) << " W\n"
      << "largest jaw opening " << max_open * 180 / M_PI << " deg, lowest tip z " << min_tip << " m, peak hinge force "
      << peak_hinge << " N\n";
  out.close(sum.str());
  std::cout << sum.str();
  write_file_atomically(o.out + "/summary.txt", sum.str());
  return 0;
}

}  // namespace dibble::app
