#include "sensors.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "state_archive.h"

namespace dibble::dem {
namespace {

template <class S>
std::unique_ptr<Sensor> make(const SensorSpec& s) {
  return std::make_unique<S>(s);
}

bool in_box(const Vec3& x, const Vec3& lo, const Vec3& hi) {
  return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
}

// Signed mass flow through an oriented plane: every step, a particle whose centre changes side
// adds +m (crossing along the normal) or -m (against it). Rate = mass / sampling interval [kg/s].
class MassFlowPlane final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override {
    return {"flow [kg/s]", "cumulative [kg]", "crossings [-]"};
  }
  // Each thread scans the slots it moves (System::for_each_block: read by one thread, they cost the
  // other's next drift a wait on every line) and lists its crossings; the masses are then added in
  // slot order, as one loop over all slots would add them. A side is written only when it changes
  // (the threads' particles share the cache lines of side_).
  void after_step(const System& sys) override {
    const Particles& p = sys.particles();
    const Vec3 n = s_.normal.normalized();
    const Vec3 u = (s_.axis_u - s_.axis_u.dot(n) * n).normalized(), v = n.cross(u);
    int64_t max_id = p.next_id;
    if (static_cast<int64_t>(side_.size()) < max_id) side_.resize(max_id, 0);
    hits_.resize(static_cast<size_t>(std::max(1, sys.settings().threads)));
    sys.for_each_block([&](int t, size_t first, size_t last) {
      std::vector<double>& hits = hits_[t];
      hits.clear();
      for (size_t i = first; i < last; ++i) {
        const Vec3 d = p.x[i] - s_.point;
        const double dn = d.dot(n);
        const int8_t s = dn >= 0 ? 1 : -1;
        int8_t& prev = side_[p.id[i]];
        if (prev == s) continue;
        if (prev != 0) {
          const bool inside = s_.half_u <= 0 || (std::fabs(d.dot(u)) <= s_.half_u && std::fabs(d.dot(v)) <= s_.half_v);
          if (inside) hits.push_back(s * p.m[i]);
        }
        prev = s;
      }
    });
    for (const auto& hits : hits_)
      for (double dm : hits) window_ += dm, ++crossings_;
  }
  std::vector<double> sample(const System& sys) override {
    const double span = sys.time() - last_t_;
    const double rate = span > 0 ? window_ / span : 0.0;
    total_ += window_;
    window_ = 0;
    last_t_ = sys.time();
    return {rate, total_, double(crossings_)};
  }

 private:
  void save_extra(StateArchive& a, const std::string& k) const override {
    a.put(k + "side", std::vector<uint8_t>(side_.begin(), side_.end()));
    a.put(k + "sums", std::vector<double>{window_, total_, last_t_});
    a.put_int(k + "crossings", crossings_);
  }
  void load_extra(const StateArchive& a, const std::string& k) override {
    std::vector<uint8_t> s;
    a.get(k + "side", s);
    side_.assign(s.begin(), s.end());
    std::vector<double> v;
    a.get(k + "sums", v);
    window_ = v.at(0), total_ = v.at(1), last_t_ = v.at(2);
    crossings_ = a.get_int(k + "crossings");
  }
  std::vector<int8_t> side_;  // by particle id: -1 behind, +1 in front, 0 unseen
  std::vector<std::vector<double>> hits_;  // per block: the signed masses that crossed this step
  double window_ = 0, total_ = 0, last_t_ = 0;
  long crossings_ = 0;
};
const SensorRegistrar reg_mass_flow_plane("mass_flow_plane", {"signed mass flow through a plane (+ along normal)", {"point", "normal", "axis_u", "half_size"}, make<MassFlowPlane>});

// Box-averaged mass flux along a direction: Q = sum_{i in box} m_i v_i . n / L, with L the box's
// length along n (exact for an axis-aligned n). The discrete form of the flux integral over the box.
class MassFlowBox final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override { return {"flow [kg/s]", "mass in box [kg]", "count [-]"}; }
  std::vector<double> sample(const System& sys) override {
    const Particles& p = sys.particles();
    const Vec3 n = s_.normal.normalized();
    const double L = ((s_.hi - s_.lo).array() * n.array().abs()).sum();
    double q = 0, mass = 0;
    long c = 0;
    for (size_t i = 0; i < p.size(); ++i)
      if (in_box(p.x[i], s_.lo, s_.hi)) q += p.m[i] * p.v[i].dot(n), mass += p.m[i], ++c;
    return {L > 0 ? q / L : 0.0, mass, double(c)};
  }
};
const SensorRegistrar reg_mass_flow_box("mass_flow_box", {"box-averaged flux sum(m v.n)/L", {"normal", "region_min", "region_max"}, make<MassFlowBox>});

class VelocityRegion final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override {
    return {"count [-]", "max speed [m/s]", "mean speed [m/s]", "mean vx [m/s]", "mean vy [m/s]", "mean vz [m/s]",
            "max |vx| [m/s]", "max |vy| [m/s]", "max |vz| [m/s]"};
  }
  std::vector<double> sample(const System& sys) override {
    const Particles& p = sys.particles();
    long c = 0;
    double vmax = 0, vsum = 0;
    Vec3 mean = Vec3::Zero(), amax = Vec3::Zero();
    for (size_t i = 0; i < p.size(); ++i) {
      if (!in_box(p.x[i], s_.lo, s_.hi)) continue;
      const double sp = p.v[i].norm();
      vmax = std::max(vmax, sp);
      vsum += sp;
      mean += p.v[i];
      amax = amax.cwiseMax(p.v[i].cwiseAbs());
      ++c;
    }
    if (c) mean /= double(c), vsum /= double(c);
    return {double(c), vmax, vsum, mean.x(), mean.y(), mean.z(), amax.x(), amax.y(), amax.z()};
  }
};
const SensorRegistrar reg_velocity_region("velocity_region", {"speed statistics in a box", {"region_min", "region_max"}, make<VelocityRegion>});

class KineticEnergy final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override {
    return {"translational [J]", "rotational [J]", "total [J]", "particles [-]"};
  }
  std::vector<double> sample(const System& sys) override {
    const Particles& p = sys.particles();
    double et = 0, er = 0;
    for (size_t i = 0; i < p.size(); ++i)
      et += 0.5 * p.m[i] * p.v[i].squaredNorm(), er += 0.5 / p.inv_i[i] * p.w[i].squaredNorm();
    return {et, er, et + er, double(p.size())};
  }
};
const SensorRegistrar reg_kinetic_energy("kinetic_energy", {"kinetic energy of the particles", {}, make<KineticEnergy>});

class Coordination final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override {
    return {"coordination [-]", "pair contacts [-]", "wall contacts [-]"};
  }
  std::vector<double> sample(const System& sys) override {
    return {sys.coordination_number(), double(sys.neighbors().touching()), double(sys.wall_contacts())};
  }
};
const SensorRegistrar reg_coordination("coordination", {"mean contacts per particle", {}, make<Coordination>});

// Energy bookkeeping of the particles (System::energy): kinetic, potential (gravity), stored in
// contact and bond springs, and the running sums of the boundary work (walls and mesh bodies on
// the particles) and of the dissipated energy (effects' dashpots, sliding and rolling friction, and
// broken bonds). "balance" = boundary work - (d kinetic + d potential + d stored + dissipated) since
// the first sample: zero up to the integration error while no particles are added or lost.
class Energy final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override {
    return {"kinetic [J]", "potential [J]", "stored [J]", "boundary work [J]", "dissipated [J]", "bonds broken [J]",
            "balance [J]"};
  }
  std::vector<double> sample(const System& sys) override {
    const auto& e = sys.energy();
    const std::vector<double> now{sys.kinetic_energy(), sys.potential_energy(), e.stored, e.boundary_work,
                                  e.dissipated + e.released};
    if (first_.empty()) first_ = now;
    const double balance = (now[3] - first_[3]) -
                           ((now[0] - first_[0]) + (now[1] - first_[1]) + (now[2] - first_[2]) + (now[4] - first_[4]));
    return {now[0], now[1], now[2], now[3], e.dissipated, e.released, balance};
  }

 private:
  void save_extra(StateArchive& a, const std::string& k) const override { a.put(k + "first", first_); }
  void load_extra(const StateArchive& a, const std::string& k) override { a.get(k + "first", first_); }
  std::vector<double> first_;
};
const SensorRegistrar reg_energy("energy", {"kinetic, potential, stored, the walls' and bodies' work on the particles, dissipated, and the balance of these since the first sample (docs/planting.md, Energy bookkeeping)", {}, make<Energy>});

// Bed height: highest particle top (max z + r) and the mean centre height [m].
class Bed final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override { return {"top [m]", "mean z [m]"}; }
  std::vector<double> sample(const System& sys) override {
    const Particles& p = sys.particles();
    double top = 0, mean = 0;
    for (size_t i = 0; i < p.size(); ++i) top = std::max(top, p.x[i].z() + p.r[i]), mean += p.x[i].z();
    return {top, p.size() ? mean / double(p.size()) : 0.0};
  }
};
const SensorRegistrar reg_bed("bed", {"highest particle top and mean height", {}, make<Bed>});

// Bond statistics: intact bonds, bonds broken since the last sample, and totals by mode.
class Bonds final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override {
    return {"intact [-]", "broken in interval [-]", "broken total [-]", "tension total [-]", "shear total [-]",
            "formed total [-]", "lost with particles [-]"};
  }
  std::vector<double> sample(const System& sys) override {
    const BondList& b = sys.bonds();
    const long in_interval = b.broken() - last_broken_;
    last_broken_ = b.broken();
    return {double(b.size()), double(in_interval), double(b.broken()), double(b.broken_tension()),
            double(b.broken() - b.broken_tension()), double(b.formed()), double(b.lost())};
  }

 private:
  void save_extra(StateArchive& a, const std::string& k) const override { a.put_int(k + "last_broken", last_broken_); }
  void load_extra(const StateArchive& a, const std::string& k) override { last_broken_ = a.get_int(k + "last_broken"); }
  long last_broken_ = 0;
};
const SensorRegistrar reg_bonds("bonds", {"intact and broken bonds", {}, make<Bonds>});

// Load on one planar wall: force and torque about the wall's point, summed over its contacts [N, N m].
class WallLoadSensor final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override {
    return {"fx [N]", "fy [N]", "fz [N]", "tx [N m]", "ty [N m]", "tz [N m]"};
  }
  std::vector<double> sample(const System& sys) override {
    const auto& walls = sys.walls();
    for (size_t w = 0; w < walls.size(); ++w)
      if (walls[w].name == s_.wall && w < sys.wall_loads().size()) {
        const WallLoad& l = sys.wall_loads()[w];
        return {l.force.x(), l.force.y(), l.force.z(), l.torque.x(), l.torque.y(), l.torque.z()};
      }
    return {0, 0, 0, 0, 0, 0};
  }
};
const SensorRegistrar reg_wall_load("wall_load", {"force and torque on a planar wall", {"wall"}, make<WallLoadSensor>});

// Load on a mesh body: force and torque about its reference point at the sample step, and averaged
// over the steps since the previous sample (from the body's running sums) [N, N m].
class BodyLoadSensor final : public Sensor {
 public:
  using Sensor::Sensor;
  std::vector<std::string> columns() const override {
    return {"fx [N]",        "fy [N]",        "fz [N]",        "tx [N m]",        "ty [N m]",        "tz [N m]",
            "fx_mean [N]",   "fy_mean [N]",   "fz_mean [N]",   "tx_mean [N m]",   "ty_mean [N m]",   "tz_mean [N m]"};
  }
  std::vector<double> sample(const System& sys) override {
    const MeshBody* b = sys.meshes().find(s_.wall);
    if (!b) return std::vector<double>(12, 0.0);
    const long n = b->steps_total - steps_;
    const Vec3 f = n > 0 ? Vec3((b->load_total.force - mark_.force) / double(n)) : b->load.force;
    const Vec3 t = n > 0 ? Vec3((b->load_total.torque - mark_.torque) / double(n)) : b->load.torque;
    mark_ = b->load_total;
    steps_ = b->steps_total;
    const BodyLoad& l = b->load;
    return {l.force.x(), l.force.y(), l.force.z(), l.torque.x(), l.torque.y(), l.torque.z(),
            f.x(),       f.y(),       f.z(),       t.x(),        t.y(),        t.z()};
  }

 private:
  void save_extra(StateArchive& a, const std::string& k) const override {
    a.put(k + "mark", std::vector<Vec3>{mark_.force, mark_.torque});
    a.put_int(k + "steps", steps_);
  }
  void load_extra(const StateArchive& a, const std::string& k) override {
    std::vector<Vec3> m;
    a.get(k + "mark", m);
    mark_ = {m.at(0), m.at(1)};
    steps_ = a.get_int(k + "steps");
  }
  BodyLoad mark_;
  long steps_ = 0;
};
const SensorRegistrar reg_body_load("body_load", {"force and torque on a mesh body, at the sample and averaged since the previous sample", {"body"}, make<BodyLoadSensor>});

}  // namespace

Registry<SensorKind>& sensor_kinds() {
  static Registry<SensorKind> r("sensor type");
  return r;
}

std::vector<std::string> sensor_types() { return sensor_kinds().names(); }

std::unique_ptr<Sensor> make_sensor(const SensorSpec& s) { return sensor_kinds().at(s.type).make(s); }

}  // namespace dibble::dem
