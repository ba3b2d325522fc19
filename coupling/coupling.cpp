#include "coupling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace dibble::coupling {

Coupling::Coupling(dem::System& sys, Driver& driver, CouplingSettings s) : d_(driver), s_(s), sys_(&sys) {
  if (s_.substeps < 1) throw std::invalid_argument("coupling: substeps must be at least 1");
  dt_ = sys.settings().dt;
  first_ = sys.mesh_bodies().size();
  const auto bodies = d_.bodies();
  nb_ = static_cast<int>(bodies.size());
  for (int b = 0; b < nb_; ++b) {
    const BodyState st = d_.state(b);
    dem::TriMesh m = bodies[b].mesh;
    for (Vec3& v : m.vertices) v += st.x;  // at the reference point, body axes = world axes
    dem::MeshMotion ext;
    ext.kind = dem::MeshMotion::Kind::External;
    sys.mesh_bodies().emplace_back(bodies[b].name, std::move(m), bodies[b].material, st.x, ext);
    sys.mesh_bodies().back().set_state(st.x, st.q, Vec3::Zero(), Vec3::Zero());
    s0_.push_back(st);
    com_off_.push_back(st.q.inverse() * (d_.com(b) - st.x));
  }
  s1_ = s0_;
  sum_.assign(nb_, {});
  last_.assign(nb_, {});
  avg_.assign(nb_, {});
  dem_impulse_.assign(nb_, Vec3::Zero());
  applied_impulse_.assign(nb_, Vec3::Zero());
  k_ = s_.substeps;
  sys.invalidate();
}

void Coupling::start_interval(dem::System& sys) {
  const double delta = s_.substeps * dt_;
  if (!started_) {
    mech_start_ = sys.time() - d_.time();
    // The free surface before planting, for the hole left behind (columns one diameter wide).
    double rmax = 0;
    for (double r : sys.particles().r) rmax = std::max(rmax, r);
    surface_before_ = dem::SurfaceMap::of(sys.particles(), sys.settings().domain_lo, sys.settings().domain_hi,
                                          std::max(2 * rmax, 1e-6), true);
  }
  for (const auto& [name, t] : d_.events(d_.time(), d_.time() + delta)) pending_events_.push_back({name, t + mech_start_});
  for (int b = 0; b < nb_; ++b) {
    s0_[b] = d_.state(b);
    if (started_) {
      d_.apply_load(b, avg_[b].force, avg_[b].torque);
      applied_impulse_[b] += avg_[b].force * delta;
    }
  }
  d_.step(delta);
  for (int b = 0; b < nb_; ++b) s1_[b] = d_.state(b);
  // Entry and exit of the focus (cup 0's tip) through the free surface before planting.
  const Vec3 tip = d_.focus();
  const double surface = surface_height(tip);
  if (std::isfinite(surface)) {
    if (!entered_ && tip.z() < surface) entered_ = true, pending_events_.push_back({"entry", sys.time() + delta});
    else if (entered_ && !exited_ && tip.z() > surface) exited_ = true, pending_events_.push_back({"exit", sys.time() + delta});
  }
  started_ = true;
  k_ = 0;
}

BodyState Coupling::interpolate(int b, double s) const {
  BodyState r;
  r.x = (1 - s) * s0_[b].x + s * s1_[b].x;
  r.q = s0_[b].q.slerp(s, s1_[b].q);
  r.v = (1 - s) * s0_[b].v + s * s1_[b].v;
  r.w = (1 - s) * s0_[b].w + s * s1_[b].w;
  return r;
}

void Coupling::before_step(dem::System& sys) {
  // The coming step evaluates forces at time() + dt (the very first call, before prepare(), at time()).
  const bool running = started_ || sys.time() + 0.5 * dt_ >= s_.start_time;
  if (first_call_ && !sys.steps()) {  // before prepare(): forces at time() itself
    first_call_ = false;
    for (int b = 0; b < nb_; ++b)
      sys.mesh_bodies()[first_ + b].set_state(s0_[b].x, s0_[b].q, running ? s0_[b].v : Vec3::Zero(),
                                              running ? s0_[b].w : Vec3::Zero());
    return;
  }
  if (!running) {
    for (int b = 0; b < nb_; ++b) sys.mesh_bodies()[first_ + b].set_state(s0_[b].x, s0_[b].q, Vec3::Zero(), Vec3::Zero());
    return;
  }
  if (k_ == s_.substeps) start_interval(sys);
  const double s = double(k_ + 1) / s_.substeps;
  for (int b = 0; b < nb_; ++b) {
    const BodyState st = interpolate(b, s);
    sys.mesh_bodies()[first_ + b].set_state(st.x, st.q, st.v, st.w);
  }
}

void Coupling::after_step(dem::System& sys) {
  if (!started_ || k_ >= s_.substeps) return;
  for (int b = 0; b < nb_; ++b) {
    const dem::MeshBody& mb = sys.mesh_bodies()[first_ + b];
    const dem::BodyLoad& L = mb.load;
    const Vec3 com = mb.position() + mb.orientation() * com_off_[b];
    dem::BodyLoad c{L.force, L.torque + (mb.position() - com).cross(L.force)};  // about the COM
    sum_[b].force += c.force, sum_[b].torque += c.torque;
    last_[b] = c;
    dem_impulse_[b] += L.force * dt_;
  }
  // Events (a cup's lowest point, maximum opening): the soil's speed around the tip, and a frame.
  for (auto it = pending_events_.begin(); it != pending_events_.end();) {
    if (sys.time() + 0.5 * dt_ < it->second) {
      ++it;
      continue;
    }
    const Vec3 c = d_.focus();
    double vmax = 0, vsum = 0;
    long n = 0;
    const auto& p = sys.particles();
    for (size_t i = 0; i < p.size(); ++i)
      if ((p.x[i] - c).norm() < 0.06) vmax = std::max(vmax, p.v[i].norm()), vsum += p.v[i].norm(), ++n;
    std::ostringstream os;
    os << it->first << " at t = " << sys.time() << " s: largest particle speed within 60 mm of the tip " << vmax
       << " m/s (mean " << (n ? vsum / n : 0) << " m/s over " << n << " particles)";
    event_notes_.push_back(os.str());
    event_rows_.insert(event_rows_.end(), {sys.time(), double(event_code(it->first)), vmax, n ? vsum / n : 0.0});
    frame_ = true;
    it = pending_events_.erase(it);
  }
  if (++k_ == s_.substeps) {
    for (int b = 0; b < nb_; ++b) {
      avg_[b] = s_.instantaneous ? last_[b] : dem::BodyLoad{sum_[b].force / s_.substeps, sum_[b].torque / s_.substeps};
      sum_[b] = {};
    }
    ++intervals_;
    const double t = sys.time();
    if (t + 1e-12 >= next_record_) {
      next_record_ = t + s_.record_interval;
      rows_.push_back(t);
      const auto r = d_.row();
      rows_.insert(rows_.end(), r.begin(), r.end());
    }
  }
}

void Coupling::record(dem::H5Writer& out) {
  const auto cols = d_.columns();
  if (!cols.empty() && !rows_.empty()) out.append_rows("mechanism", cols, rows_);
  rows_.clear();
  static const std::string header = [] {  // "event [1 lowest point, 2 max opening, ...]": the codes' names
    std::string h = "event [";
    for (size_t k = 0; k < event_kinds().size(); ++k) h += (k ? ", " : "") + std::to_string(k + 1) + " " + event_kinds()[k];
    return h + "]";
  }();
  out.append_rows("events", {header, "max speed near tip [m/s]",
                             "mean speed [m/s]"},
                  event_rows_);
  event_rows_.clear();
  if (started_) {
    const dem::HoleGeometry g = hole_now();
    out.append_row("hole", {"depth [m]", "length [m]", "width [m]", "columns [-]"}, sys_->time(),
                   {g.depth, g.length, g.width, double(g.columns)});
  }
}

bool Coupling::wants_frame() {
  const bool f = frame_;
  frame_ = false;
  return f;
}

std::string Coupling::summary() const {
  std::ostringstream os;
  Vec3 dem = Vec3::Zero(), applied = Vec3::Zero();
  for (int b = 0; b < nb_; ++b) dem += dem_impulse_[b], applied += applied_impulse_[b];
  os << "coupling: " << nb_ << " bodies, " << s_.substeps << " DEM steps per mechanism step (" << s_.substeps * dt_
     << " s), " << intervals_ << " intervals from t = " << s_.start_time << " s; soil impulse on the bodies ["
     << dem.x() << ", " << dem.y() << ", " << dem.z() << "] N s, passed to the mechanism [" << applied.x() << ", "
     << applied.y() << ", " << applied.z() << "] N s (the last interval's loads are still pending)\n";
  for (const auto& e : event_notes_) os << "  " << e << "\n";
  if (started_ && !surface_before_.top.empty()) {
    const dem::HoleGeometry g = hole_now();
    os << "  planting hole (free surface before vs now, columns of " << surface_before_.h * 1e3 << " mm, deeper than "
       << surface_before_.h * 1e3 << " mm): depth " << g.depth << " m, length " << g.length << " m, width " << g.width
       << " m\n";
  }
  return os.str();
}

const std::vector<std::string>& event_kinds() {
  static const std::vector<std::string> k{"lowest point", "max opening", "entry", "exit"};
  return k;
}

int Coupling::event_code(const std::string& name) {
  const auto& k = event_kinds();
  const auto it = std::find(k.begin(), k.end(), name);
  return it == k.end() ? 0 : static_cast<int>(it - k.begin()) + 1;
}

double Coupling::surface_height(const Vec3& x) const {
  const dem::SurfaceMap& m = surface_before_;
  const int ix = int(std::floor((x.x() - m.lo.x()) / m.h)), iy = int(std::floor((x.y() - m.lo.y()) / m.h));
  if (m.top.empty() || ix < 0 || iy < 0 || ix >= m.nx || iy >= m.ny) return -std::numeric_limits<double>::infinity();
  return m.top[size_t(iy) * m.nx + ix];
}

// The hole: columns of the free surface (one particle diameter wide) that dropped by more than a
// diameter since planting started.
dem::HoleGeometry Coupling::hole_now() const {
  const dem::SurfaceMap& m = surface_before_;
  const auto after = dem::SurfaceMap::of(sys_->particles(), m.lo, m.lo + Vec3(m.nx * m.h, m.ny * m.h, 0), m.h, true);
  return dem::hole_between(m, after, m.h);
}

}  // namespace dibble::coupling
