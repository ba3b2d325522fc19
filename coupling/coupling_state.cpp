// Checkpoints of the coupling (Coupling::save / load): the mechanism's state and everything the
// interval in progress carries, so that a continued run repeats the uninterrupted one exactly.
#include <sstream>
#include <stdexcept>

#include "coupling.h"
#include "state_archive.h"

namespace dibble::coupling {
namespace {

std::vector<double> flatten(const std::vector<BodyState>& s) {
  std::vector<double> v;
  for (const auto& b : s)
    v.insert(v.end(), {b.x.x(), b.x.y(), b.x.z(), b.q.w(), b.q.x(), b.q.y(), b.q.z(), b.v.x(), b.v.y(), b.v.z(),
                       b.w.x(), b.w.y(), b.w.z()});
  return v;
}

std::vector<BodyState> unflatten(const std::vector<double>& v) {
  std::vector<BodyState> s(v.size() / 13);
  for (size_t b = 0; b < s.size(); ++b) {
    const double* d = v.data() + 13 * b;
    s[b] = {Vec3(d[0], d[1], d[2]), Quat(d[3], d[4], d[5], d[6]), Vec3(d[7], d[8], d[9]), Vec3(d[10], d[11], d[12])};
  }
  return s;
}

std::vector<Vec3> loads(const std::vector<dem::BodyLoad>& l) {
  std::vector<Vec3> v;
  for (const auto& x : l) v.push_back(x.force), v.push_back(x.torque);
  return v;
}

std::vector<dem::BodyLoad> unloads(const std::vector<Vec3>& v) {
  std::vector<dem::BodyLoad> l(v.size() / 2);
  for (size_t b = 0; b < l.size(); ++b) l[b] = {v[2 * b], v[2 * b + 1]};
  return l;
}

}  // namespace

void Coupling::save(dem::StateArchive& a, const std::string& k) const {
  a.put_int(k + "started", started_);
  if (!started_) return;
  a.put(k + "mechanism", d_.save_state());
  // Entries 5 and 6 held the planting observer's entry and exit flags before it was one; it keeps
  // its own now (experiments/planting_observer.cpp), and reads them there from older checkpoints.
  a.put(k + "counts", std::vector<int64_t>{k_, first_call_, frame_, intervals_, nb_, 0, 0});
  a.put(k + "clock", std::vector<double>{mech_start_, next_record_});
  a.put(k + "s0", flatten(s0_)), a.put(k + "s1", flatten(s1_));
  a.put(k + "sum", loads(sum_)), a.put(k + "last", loads(last_)), a.put(k + "avg", loads(avg_));
  a.put(k + "dem_impulse", dem_impulse_), a.put(k + "applied_impulse", applied_impulse_);
  std::string names, notes;
  std::vector<double> times;
  for (const auto& [n, t] : pending_events_) names += n + "\n", times.push_back(t);
  for (const auto& n : event_notes_) notes += n + "\n";
  a.put_text(k + "pending_events", names), a.put(k + "pending_times", times);
  a.put_text(k + "event_notes", notes);
  for (const auto& o : observers_) o->save(a, k);
}

std::vector<std::string> Coupling::load(const dem::StateArchive& a, const std::string& k) {
  if (!a.get_int(k + "started"))
    return {"the mechanism had not started at the checkpoint: it starts at t = " + std::to_string(s_.start_time) +
            " s from this scenario's settings"};
  std::vector<int64_t> c;
  a.get(k + "counts", c);
  if (c.at(4) != nb_)
    throw std::runtime_error("checkpoint " + a.source() + ": the coupling there drove " + std::to_string(c[4]) +
                             " bodies, here " + std::to_string(nb_) + " (a changed mechanism continues only from a "
                             "checkpoint before coupling.start_time)");
  std::vector<double> mech;
  a.get(k + "mechanism", mech);
  d_.load_state(mech);
  k_ = static_cast<int>(c[0]), first_call_ = c[1], frame_ = c[2], intervals_ = c[3];
  started_ = true;
  std::vector<double> clock, v;
  a.get(k + "clock", clock);
  mech_start_ = clock.at(0), next_record_ = clock.at(1);
  a.get(k + "s0", v), s0_ = unflatten(v);
  a.get(k + "s1", v), s1_ = unflatten(v);
  std::vector<Vec3> l;
  a.get(k + "sum", l), sum_ = unloads(l);
  a.get(k + "last", l), last_ = unloads(l);
  a.get(k + "avg", l), avg_ = unloads(l);
  a.get(k + "dem_impulse", dem_impulse_), a.get(k + "applied_impulse", applied_impulse_);
  pending_events_.clear();
  {
    std::vector<double> times;
    a.get(k + "pending_times", times);
    std::istringstream names(a.get_text(k + "pending_events"));
    std::string n;
    for (double t : times)
      if (std::getline(names, n)) pending_events_.push_back({n, t});
  }
  event_notes_.clear();
  {
    std::istringstream notes(a.get_text(k + "event_notes"));
    std::string n;
    while (std::getline(notes, n)) event_notes_.push_back(n);
  }
  for (auto& o : observers_) o->load(a, k);
  return {};
}

}  // namespace dibble::coupling
