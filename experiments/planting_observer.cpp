// What the planting experiment watches in a coupled run (coupling/observer.h), registered as the
// observer "planting" (the default of [coupling] observers):
//   - the free surface before planting (columns one particle diameter wide), taken when the
//     mechanism starts;
//   - the entry and exit of the driver's focus (cup 0's tip) through that surface: the events
//     "entry" and "exit";
//   - at every event, the soil's speed within 60 mm of the tip (largest and mean): the "max speed
//     near tip" and "mean speed" of /series/events, and a summary line;
//   - the hole left behind: /series/hole (depth, length, width, columns) and a summary line.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "observer.h"
#include "surface_map.h"

namespace dibble::experiments {
namespace {

constexpr double kSpeedRadius = 0.06;  // [m] around the tip: the soil a planting cup sets moving

class PlantingObserver final : public coupling::CouplingObserver {
 public:
  void on_start(const dem::System& sys) override {
    double rmax = 0;
    for (double r : sys.particles().r) rmax = std::max(rmax, r);
    before_ = dem::SurfaceMap::of(sys.particles(), sys.settings().domain_lo, sys.settings().domain_hi, std::max(2 * rmax, 1e-6), true);
  }

  std::vector<std::pair<std::string, double>> after_interval(const dem::System&, const Vec3& tip, double t_end) override {
    const double surface = surface_height(tip);
    if (!std::isfinite(surface)) return {};
    if (!entered_ && tip.z() < surface) return entered_ = true, std::vector<std::pair<std::string, double>>{{"entry", t_end}};
    if (entered_ && !exited_ && tip.z() > surface) return exited_ = true, std::vector<std::pair<std::string, double>>{{"exit", t_end}};
    return {};
  }

  std::vector<std::string> event_columns() const override { return {"max speed near tip [m/s]", "mean speed [m/s]"}; }

  coupling::EventRecord on_event(const dem::System& sys, const Vec3& tip, const std::string&) override {
    double vmax = 0, vsum = 0;
    long n = 0;
    const auto& p = sys.particles();
    for (size_t i = 0; i < p.size(); ++i)
      if ((p.x[i] - tip).norm() < kSpeedRadius) vmax = std::max(vmax, p.v[i].norm()), vsum += p.v[i].norm(), ++n;
    std::ostringstream os;
    os << "largest particle speed within 60 mm of the tip " << vmax << " m/s (mean " << (n ? vsum / n : 0) << " m/s over " << n
       << " particles)";
    return {os.str(), {vmax, n ? vsum / n : 0.0}};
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
};

const coupling::ObserverRegistrar reg("planting", [] { return std::make_unique<PlantingObserver>(); });

}  // namespace
}  // namespace dibble::experiments
