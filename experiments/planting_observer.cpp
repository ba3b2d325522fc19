// What the planting experiment watches in a coupled run (coupling/observer.h), registered as the
// observer "planting" (the default of [coupling] observers):
//   - the free surface before planting (columns one particle diameter wide), taken when the
//     mechanism starts;
//   - the entry and exit of the driver's focus (cup 0's tip) through that surface: the events
//     "entry" and "exit";
//   - at every event, the soil's speed (event_speeds below): at the contact interface (the particles
//     touching cup 0 and its jaws, the seed's Figs. 7-8), one diameter off it, and within 60 mm of
//     the tip: columns of /series/events, and a summary line;
//   - the hole left behind: /series/hole (depth, length, width, columns) and a summary line.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "observer.h"
#include "tri_closest.h"
#include "surface_map.h"

namespace dibble::experiments {
namespace {

constexpr double kSpeedRadius = 0.06;  // [m] around the tip: the soil a planting cup sets moving

// The soil's speed at an event. The seed (Zeng et al. 2021, Figs. 7-8) reports "the maximum velocity
// of soil particles at the contact interface" from EDEM's speed colouring: the lab-frame speed of
// the soil the duckbill touches. "At the contact interface" is read three ways, so that a result's
// sensitivity to the reading shows: touching (the centre within its radius of cup 0's or its jaws'
// surfaces: the particles in contact), one layer (within 3 radii: the touching ones and the next
// diameter), and the older 60 mm sphere around the tip.
struct EventSpeeds {
  double touch_max = 0, touch_mean = 0, layer_max = 0, near_max = 0, near_mean = 0;
  long touching = 0, near = 0;
};

// Distance from x to the nearest surface of the bodies, when below `reach` (else +inf).
double distance_to(const std::vector<const dem::MeshBody*>& bodies, const Vec3& x, double reach) {
  double best = std::numeric_limits<double>::infinity();
  for (const dem::MeshBody* b : bodies) best = std::min(best, b->surface_distance(x, reach));
  return best;
}

EventSpeeds event_speeds(const dem::System& sys, const Vec3& tip) {
  std::vector<const dem::MeshBody*> cup;  // cup 0 and its jaws (mechanism/planter.cpp's link names)
  for (const char* n : {"cup0", "cup0_jaw_front", "cup0_jaw_rear"})
    if (const dem::MeshBody* b = sys.meshes().find(n)) cup.push_back(b);
  EventSpeeds s;
  double touch_sum = 0, near_sum = 0;
  const auto& p = sys.particles();
  for (size_t i = 0; i < p.size(); ++i) {
    const double speed = p.v[i].norm();
    if ((p.x[i] - tip).norm() < kSpeedRadius) s.near_max = std::max(s.near_max, speed), near_sum += speed, ++s.near;
    if (cup.empty()) continue;
    const double d = distance_to(cup, p.x[i], 3 * p.r[i]);
    if (d <= 3 * p.r[i]) s.layer_max = std::max(s.layer_max, speed);
    if (d <= p.r[i]) s.touch_max = std::max(s.touch_max, speed), touch_sum += speed, ++s.touching;
  }
  s.touch_mean = s.touching ? touch_sum / s.touching : 0.0;
  s.near_mean = s.near ? near_sum / s.near : 0.0;
  if (cup.empty()) s.touch_max = s.touch_mean = s.layer_max = std::numeric_limits<double>::quiet_NaN();
  return s;
}

class PlantingObserver final : public coupling::CouplingObserver {
 public:
  void on_start(const dem::System& sys) override {
    double rmax = 0;
    for (double r : sys.particles().r) rmax = std::max(rmax, r);
    before_ = dem::SurfaceMap::of(sys.particles(), sys.settings().domain_lo, sys.settings().domain_hi, std::max(2 * rmax, 1e-6), true);
  }

  // The surface is rough on the scale of a column (one particle diameter): a tip entering at a
  // slant can pass under one column's top particle and, still going down, come into the next
  // column above its lower top. So the exit counts only while the tip rises (it goes down, then
  // up, once a cycle): before 2026-12-24 that grazing was taken for the exit 3-6 ms after the
  // entry (2 of 6 seed-scale packings), and the phases after it were wrong.
  std::vector<std::pair<std::string, double>> after_interval(const dem::System&, const Vec3& tip, double t_end) override {
    const bool rising = tip.z() > last_tip_z_;  // false at the first interval (NaN)
    last_tip_z_ = tip.z();
    const double surface = surface_height(tip);
    if (!std::isfinite(surface)) return {};
    if (!entered_ && tip.z() < surface) return entered_ = true, std::vector<std::pair<std::string, double>>{{"entry", t_end}};
    if (entered_ && !exited_ && rising && tip.z() > surface)
      return exited_ = true, std::vector<std::pair<std::string, double>>{{"exit", t_end}};
    return {};
  }

  std::vector<std::string> event_columns() const override {
    return {"max speed near tip [m/s]", "mean speed [m/s]", "max speed touching cup [m/s]", "mean speed touching cup [m/s]",
            "particles touching cup [-]", "max speed within one diameter of cup [m/s]"};
  }

  coupling::EventRecord on_event(const dem::System& sys, const Vec3& tip, const std::string&) override {
    const EventSpeeds s = event_speeds(sys, tip);
    std::ostringstream os;
    os << "largest particle speed touching cup 0 " << s.touch_max << " m/s (mean " << s.touch_mean << " m/s over " << s.touching
       << " particles), within one diameter of it " << s.layer_max << " m/s, within 60 mm of the tip " << s.near_max << " m/s (mean "
       << s.near_mean << " m/s over " << s.near << " particles)";
    return {os.str(), {s.near_max, s.near_mean, s.touch_max, s.touch_mean, double(s.touching), s.layer_max}};
  }

  void record(dem::H5Writer& out, const dem::System& sys) override {
    const dem::HoleGeometry g = hole_now(sys);
    out.append_row("hole", {"depth [m]", "length [m]", "width [m]", "columns [-]"}, sys.time(),
                   {g.depth, g.length, g.width, double(g.columns)});
  }

  std::string summary(const dem::System& sys) const override {
    if (before_.top.empty()) return "";
    const dem::HoleGeometry g = hole_now(sys);
    std::ostringstream os;
    os << "  planting hole (free surface before vs now, columns of " << before_.h * 1e3 << " mm, deeper than " << before_.h * 1e3
       << " mm): depth " << g.depth << " m, length " << g.length << " m, width " << g.width << " m\n";
    return os.str();
  }

  // The keys the coupling itself wrote before this was an observer, so older checkpoints load.
  void save(dem::StateArchive& a, const std::string& k) const override {
    a.put(k + "surface/grid", std::vector<double>{before_.lo.x(), before_.lo.y(), before_.lo.z(), before_.h, double(before_.nx),
                                                  double(before_.ny)});
    a.put(k + "surface/top", before_.top);
    a.put(k + "planting/entry_exit", std::vector<int64_t>{entered_, exited_});
    a.put_double(k + "planting/last_tip_z", last_tip_z_);
  }
  void load(const dem::StateArchive& a, const std::string& k) override {
    std::vector<double> v;
    a.get(k + "surface/grid", v);
    before_.lo = Vec3(v.at(0), v.at(1), v.at(2)), before_.h = v.at(3);
    before_.nx = static_cast<int>(v.at(4)), before_.ny = static_cast<int>(v.at(5));
    a.get(k + "surface/top", before_.top);
    std::vector<int64_t> f;
    if (a.has(k + "planting/entry_exit")) {
      a.get(k + "planting/entry_exit", f);
    } else {  // a checkpoint from before: entries 5 and 6 of the coupling's counts
      a.get(k + "counts", f);
      f = {f.at(5), f.at(6)};
    }
    entered_ = f.at(0), exited_ = f.at(1);
    // A checkpoint from before 2026-12-24 has no last tip height: the first interval after it
    // then does not count as rising (an exit is at most one interval later than in one run).
    last_tip_z_ = std::numeric_limits<double>::quiet_NaN();
    if (a.has(k + "planting/last_tip_z")) last_tip_z_ = a.get_double(k + "planting/last_tip_z");
  }

 private:
  double surface_height(const Vec3& x) const {  // the free surface before planting above x (-inf: none)
    const dem::SurfaceMap& m = before_;
    const int ix = int(std::floor((x.x() - m.lo.x()) / m.h)), iy = int(std::floor((x.y() - m.lo.y()) / m.h));
    if (m.top.empty() || ix < 0 || iy < 0 || ix >= m.nx || iy >= m.ny) return -std::numeric_limits<double>::infinity();
    return m.top[size_t(iy) * m.nx + ix];
  }
  // The hole: columns of the free surface that dropped by more than a column width since planting started.
  dem::HoleGeometry hole_now(const dem::System& sys) const {
    const auto after = dem::SurfaceMap::of(sys.particles(), before_.lo, before_.lo + Vec3(before_.nx * before_.h, before_.ny * before_.h, 0),
                                           before_.h, true);
    return dem::hole_between(before_, after, before_.h);
  }

  dem::SurfaceMap before_;
  bool entered_ = false, exited_ = false;  // the tip crossed the surface downwards / upwards
  double last_tip_z_ = std::numeric_limits<double>::quiet_NaN();  // the tip's height at the last interval
};

const coupling::ObserverRegistrar reg("planting", [] { return std::make_unique<PlantingObserver>(); });

}  // namespace
}  // namespace dibble::experiments
