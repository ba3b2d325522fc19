#include "coupling.h"

#include <algorithm>
#include <cmath>
#include <iostream>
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
    sys.mesh_bodies().back().set_contacts(s_.idle_contacts || s_.start_time <= 0);  // before the factories run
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
    for (auto& o : observers_) o->on_start(sys);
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
  const Vec3 focus = d_.focus();
  for (auto& o : observers_)
    for (auto& ev : o->after_interval(sys, focus, sys.time() + delta)) pending_events_.push_back(ev);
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

void Coupling::set_contacts(dem::System& sys, bool on) {
  if (nb_ == 0 || on == sys.mesh_bodies()[first_].contacts()) return;
  for (int b = 0; b < nb_; ++b) sys.mesh_bodies()[first_ + b].set_contacts(on);
  if (!on || started_) return;  // started_: a run restored after the start, the bodies in their soil
  // Switched on: a particle whose centre lies within its radius of a body's surface now overlaps it
  // (the planter started inside the soil, or soil had not settled out of its way).
  const auto& p = sys.particles();
  long n = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    bool hit = false;
    for (int b = 0; b < nb_ && !hit; ++b) hit = sys.mesh_bodies()[first_ + b].surface_distance(p.x[i], p.r[i]) < p.r[i];
    n += hit;
  }
  overlapping_at_start_ = n;
  std::ostringstream os;
  os << "the planter's bodies take contacts from t = " << sys.time() << " s";
  if (n) os << ": " << n << " particles overlap them then (they start inside the soil; see coupling.idle_planter)";
  event_notes_.push_back(os.str());
  if (n) std::cerr << "warning: coupling: " << os.str() << "\n";
}

void Coupling::before_step(dem::System& sys) {
  // The coming step evaluates forces at time() + dt (the very first call, before prepare(), at time()).
  const bool running = started_ || sys.time() + 0.5 * dt_ >= s_.start_time;
  set_contacts(sys, running || s_.idle_contacts);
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
  // Events (a cup's lowest point, maximum opening, the observers'): a row, a note, and a frame.
  for (auto it = pending_events_.begin(); it != pending_events_.end();) {
    if (sys.time() + 0.5 * dt_ < it->second) {
      ++it;
      continue;
    }
    std::vector<double> row{sys.time(), double(event_code(it->first))};
    std::ostringstream os;
    os << it->first << " at t = " << sys.time() << " s";
    for (auto& o : observers_) {
      const EventRecord r = o->on_event(sys, d_.focus(), it->first);
      if (!r.note.empty()) os << ": " << r.note;
      row.insert(row.end(), r.values.begin(), r.values.end());
    }
    event_notes_.push_back(os.str());
    event_rows_.insert(event_rows_.end(), row.begin(), row.end());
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
  std::vector<std::string> columns{header};
  for (const auto& o : observers_)
    for (const auto& c : o->event_columns()) columns.push_back(c);
  out.append_rows("events", columns, event_rows_);
  event_rows_.clear();
  if (started_)
    for (auto& o : observers_) o->record(out, *sys_);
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
  if (started_)
    for (const auto& o : observers_) os << o->summary(*sys_);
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

Registry<ObserverFactory>& coupling_observers() {
  static Registry<ObserverFactory> r("coupling observer");
  return r;
}

}  // namespace dibble::coupling
