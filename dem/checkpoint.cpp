// Checkpoints of the DEM state: every member that the next step reads, stored exactly (see
// state_archive.h). Derived data that a step recomputes from these (per-thread buffers, wall
// planes of the step) is not stored. Keys end in '/' where they are a prefix.
#include <cmath>
#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "factories.h"
#include "mesh_walls.h"
#include "sensors.h"

#include "state_archive.h"
#include "system.h"

namespace dibble::dem {
namespace {

std::runtime_error mismatch(const StateArchive& a, const std::string& what) {
  return std::runtime_error("checkpoint " + a.source() + ": " + what);
}

// `blocks` blocks of `from` doubles, each copied to the front of a block of `to` (the rest zero).
std::vector<double> widen(const std::vector<double>& v, size_t blocks, int from, int to) {
  std::vector<double> out(blocks * to, 0.0);
  for (size_t b = 0; b < blocks; ++b) std::copy_n(v.begin() + b * from, from, out.begin() + b * to);
  return out;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream is(s);
  for (std::string l; std::getline(is, l);) v.push_back(l);
  return v;
}

// A continuation may add effects whose history comes after the existing ones (extras, the last
// role): every pair's old layout must be the start of its new one ("soil-soil: mindlin:3 cdt:4").
std::string layout_problem(const std::string& old_layout, const std::string& new_layout) {
  const auto o = lines(old_layout), n = lines(new_layout);
  if (o.size() != n.size()) return "the material pairs differ";
  for (size_t k = 0; k < o.size(); ++k)
    if (n[k].compare(0, o[k].size(), o[k]) != 0 || (n[k].size() > o[k].size() && n[k][o[k].size()] != ' '))
      return "pair history '" + o[k] + "' became '" + n[k] + "'";
  return "";
}

}  // namespace

void Particles::save(StateArchive& a, const std::string& k) const {
  a.put(k + "x", x), a.put(k + "v", v), a.put(k + "w", w), a.put(k + "f", f), a.put(k + "t", t);
  a.put(k + "f_ext", f_ext), a.put(k + "r", r), a.put(k + "m", m), a.put(k + "inv_m", inv_m);
  a.put(k + "inv_i", inv_i), a.put(k + "mat", mat), a.put(k + "id", id), a.put(k + "wall_hist", wall_hist);
  a.put(k + "wall_mask", wall_mask), a.put(k + "mesh_hist", mesh_hist), a.put(k + "mesh_contacts", mesh_contacts);
  a.put(k + "strides", std::vector<int64_t>{wall_stride, mesh_stride, next_id});
}

void Particles::load(const StateArchive& a, const std::string& k) {
  a.get(k + "x", x), a.get(k + "v", v), a.get(k + "w", w), a.get(k + "f", f), a.get(k + "t", t);
  a.get(k + "f_ext", f_ext), a.get(k + "r", r), a.get(k + "m", m), a.get(k + "inv_m", inv_m);
  a.get(k + "inv_i", inv_i), a.get(k + "mat", mat), a.get(k + "id", id), a.get(k + "wall_hist", wall_hist);
  a.get(k + "wall_mask", wall_mask), a.get(k + "mesh_hist", mesh_hist), a.get(k + "mesh_contacts", mesh_contacts);
  std::vector<int64_t> s;
  a.get(k + "strides", s);
  wall_stride = static_cast<int>(s.at(0)), mesh_stride = static_cast<int>(s.at(1)), next_id = s.at(2);
}

void CellGrid::save(StateArchive& a, const std::string& k) const {
  a.put(k + "lo_h", std::vector<double>{lo.x(), lo.y(), lo.z(), h});
  a.put(k + "n", std::vector<int64_t>{nx, ny, nz});
}

void CellGrid::load(const StateArchive& a, const std::string& k) {
  std::vector<double> d;
  std::vector<int64_t> n;
  a.get(k + "lo_h", d), a.get(k + "n", n);
  lo = Vec3(d.at(0), d.at(1), d.at(2)), h = d.at(3);
  nx = static_cast<int>(n.at(0)), ny = static_cast<int>(n.at(1)), nz = static_cast<int>(n.at(2));
  rank_cells();
}

void NeighborList::save(StateArchive& a, const std::string& k) const {
  a.put(k + "offsets", offsets), a.put(k + "partner", partner), a.put(k + "hist", hist), a.put(k + "touch", touch);
  a.put(k + "row_id", row_id_), a.put(k + "partner_id", partner_id_), a.put(k + "old_row_of_id", old_row_of_id_);
  a.put_int(k + "stride", stride);
}

void NeighborList::load(const StateArchive& a, const std::string& k) {
  a.get(k + "offsets", offsets), a.get(k + "partner", partner), a.get(k + "hist", hist), a.get(k + "touch", touch);
  a.get(k + "row_id", row_id_), a.get(k + "partner_id", partner_id_), a.get(k + "old_row_of_id", old_row_of_id_);
  stride = static_cast<int>(a.get_int(k + "stride"));
}

// A bond's law is stored as the material pair a * n + b whose law it is.
static int64_t law_code(const models::PairLaw* law, const models::ContactModel& model) {
  const int n = static_cast<int>(model.materials().size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (model.law(i, j) == law) return int64_t(i) * n + j;
  throw std::logic_error("bond law not in the contact model");
}

void BondList::save(StateArchive& a, const std::string& k, const models::ContactModel& model) const {
  a.put(k + "si", si), a.put(k + "sj", sj), a.put(k + "id_i", id_i), a.put(k + "id_j", id_j);
  a.put(k + "state", state), a.put(k + "breaking", breaking);
  std::vector<int64_t> codes, done;
  for (const auto* l : law) codes.push_back(law_code(l, model));
  for (const auto* l : done_) done.push_back(law_code(l, model));
  a.put(k + "law", codes), a.put(k + "done", done);
  a.put(k + "counts", std::vector<int64_t>{stride_, formed_, broken_, broken_tension_, lost_});
  std::vector<double> ev;
  for (const auto& e : events_)
    ev.insert(ev.end(), {e.time, e.position.x(), e.position.y(), e.position.z(), double(e.id_i), double(e.id_j),
                         double(static_cast<int>(e.mode))});
  a.put(k + "events", ev);
}

void BondList::load(const StateArchive& a, const std::string& k, const models::ContactModel& model) {
  a.get(k + "si", si), a.get(k + "sj", sj), a.get(k + "id_i", id_i), a.get(k + "id_j", id_j);
  a.get(k + "state", state), a.get(k + "breaking", breaking);
  std::vector<int64_t> codes, done, c;
  a.get(k + "law", codes), a.get(k + "done", done), a.get(k + "counts", c);
  const int n = static_cast<int>(model.materials().size());
  auto decode = [&](int64_t code) {
    if (code < 0 || code >= int64_t(n) * n) throw mismatch(a, "bonds of a material pair this scenario does not have");
    const models::PairLaw* l = model.law(static_cast<int>(code / n), static_cast<int>(code % n));
    if (!l || !l->bond()) throw mismatch(a, "bonds of a pair whose law has no bond effect in this scenario");
    return l;
  };
  law.clear(), done_.clear();
  for (int64_t code : codes) law.push_back(decode(code));
  for (int64_t code : done) done_.push_back(decode(code));
  stride_ = static_cast<int>(c.at(0)), formed_ = c.at(1), broken_ = c.at(2), broken_tension_ = c.at(3), lost_ = c.at(4);
  std::vector<double> ev;
  a.get(k + "events", ev);
  events_.clear();
  for (size_t r = 0; r + 7 <= ev.size(); r += 7)
    events_.push_back({ev[r], Vec3(ev[r + 1], ev[r + 2], ev[r + 3]), int64_t(ev[r + 4]), int64_t(ev[r + 5]),
                       static_cast<models::BondBreak>(int(ev[r + 6]))});
}

void MeshBody::save_state(StateArchive& a, const std::string& k) const {
  a.put(k + "pose", std::vector<double>{x_.x(), x_.y(), x_.z(), q_.w(), q_.x(), q_.y(), q_.z()});
  a.put(k + "velocity", std::vector<Vec3>{v_, w_});
  a.put(k + "load", std::vector<Vec3>{load.force, load.torque, load_total.force, load_total.torque});
  a.put(k + "tri_force", tri_force), a.put(k + "tri_force_total", tri_force_total);
  a.put_int(k + "steps_total", steps_total);
  a.put_int(k + "placed", posed_ ? 1 : 0);
  a.put_double(k + "servo_t", servo_t_);
}

void MeshBody::load_state(const StateArchive& a, const std::string& k) {
  std::vector<double> p;
  std::vector<Vec3> v, l;
  a.get(k + "pose", p), a.get(k + "velocity", v), a.get(k + "load", l);
  x_ = Vec3(p.at(0), p.at(1), p.at(2)), q_ = Quat(p.at(3), p.at(4), p.at(5), p.at(6));
  v_ = v.at(0), w_ = v.at(1);
  load = {l.at(0), l.at(1)}, load_total = {l.at(2), l.at(3)};
  a.get(k + "tri_force", tri_force), a.get(k + "tri_force_total", tri_force_total);
  steps_total = a.get_int(k + "steps_total");
  servo_t_ = a.get_double(k + "servo_t");
  moved();
  posed_ = a.get_int(k + "placed") != 0;
}

void MeshWalls::save(StateArchive& a, const std::string& k) const {
  std::string names;
  std::vector<int64_t> tris;
  for (size_t b = 0; b < bodies_.size(); ++b) {
    names += bodies_[b].name() + "\n";
    tris.push_back(static_cast<int64_t>(bodies_[b].triangles()));
    bodies_[b].save_state(a, k + "body" + std::to_string(b) + "/");
  }
  a.put_text(k + "names", names), a.put(k + "triangles", tris);
  a.put(k + "tri_body", tri_body_), a.put(k + "tri_local", tri_local_), a.put(k + "body_first", body_first_);
  std::vector<Vec3> binned;
  std::vector<int64_t> binned_n;
  for (const auto& b : binned_) binned.insert(binned.end(), b.begin(), b.end()), binned_n.push_back(b.size());
  a.put(k + "binned", binned), a.put(k + "binned_n", binned_n), a.put(k + "binned_on", binned_on_);
  std::vector<double> pose;
  for (size_t b = 0; b < binned_x_.size(); ++b)
    pose.insert(pose.end(), {binned_x_[b].x(), binned_x_[b].y(), binned_x_[b].z(), binned_q_[b].w(), binned_q_[b].x(),
                             binned_q_[b].y(), binned_q_[b].z()});
  a.put(k + "binned_pose", pose);
  a.put(k + "cell_start", cell_start_), a.put(k + "cell_items", cell_items_), a.put(k + "last_touched", last_touched_);
  grid_.save(a, k + "grid/");
  std::vector<double> geom;
  for (const auto& g : geom_)
    geom.insert(geom.end(), {g.a.x(), g.a.y(), g.a.z(), g.b.x(), g.b.y(), g.b.z(), g.c.x(), g.c.y(), g.c.z(), g.n.x(),
                             g.n.y(), g.n.z(), g.centroid.x(), g.centroid.y(), g.centroid.z(), g.radius});
  a.put(k + "geom", geom);
  a.put(k + "counts", std::vector<int64_t>{static_cast<int64_t>(contacts_), overflow_});
}

void MeshWalls::load(const StateArchive& a, const std::string& k) {
  for (size_t b = 0; b < bodies_.size(); ++b) bodies_[b].load_state(a, k + "body" + std::to_string(b) + "/");
  a.get(k + "tri_body", tri_body_), a.get(k + "tri_local", tri_local_), a.get(k + "body_first", body_first_);
  std::vector<Vec3> binned;
  std::vector<int64_t> binned_n;
  a.get(k + "binned", binned), a.get(k + "binned_n", binned_n);
  binned_.clear();
  size_t at = 0;
  for (int64_t n : binned_n) binned_.emplace_back(binned.begin() + at, binned.begin() + at + n), at += n;
  // Which bodies the loaded bins hold (an idle planter's are not in them); a checkpoint written
  // before 2026-12-24 has no record, and every body then took contacts.
  if (a.has(k + "binned_on")) a.get(k + "binned_on", binned_on_);
  else binned_on_.assign(binned_.size(), 1);
  // The bodies' poses when binned (for drifted()'s bound); without them (a checkpoint written before
  // 2026-12-25) each step tests every vertex until the next binning records them.
  binned_x_.clear(), binned_q_.clear();
  if (a.has(k + "binned_pose")) {
    std::vector<double> pose;
    a.get(k + "binned_pose", pose);
    for (size_t r = 0; r + 7 <= pose.size(); r += 7)
      binned_x_.emplace_back(pose[r], pose[r + 1], pose[r + 2]),
          binned_q_.emplace_back(pose[r + 3], pose[r + 4], pose[r + 5], pose[r + 6]);
  }
  a.get(k + "cell_start", cell_start_), a.get(k + "cell_items", cell_items_), a.get(k + "last_touched", last_touched_);
  grid_.load(a, k + "grid/");
  std::vector<double> g;
  a.get(k + "geom", g);
  geom_.resize(g.size() / 16);
  for (size_t t = 0; t < geom_.size(); ++t) {
    const double* d = g.data() + 16 * t;
    geom_[t] = make_geom(bodies_[tri_body_[t]], tri_local_[t], Vec3(d[0], d[1], d[2]), Vec3(d[3], d[4], d[5]),
                         Vec3(d[6], d[7], d[8]), Vec3(d[9], d[10], d[11]), Vec3(d[12], d[13], d[14]), d[15]);
  }
  std::vector<int64_t> c;
  a.get(k + "counts", c);
  contacts_ = static_cast<size_t>(c.at(0)), overflow_ = c.at(1);
  near_stale_ = true;  // the near lists follow from the loaded bins and the System's x_at_build
  // A moving body's triangles away from the bed may be stale in the file: the next update()
  // places every triangle of a moving body again (no near lists yet), a fixed body's are never stale.
  wanted_valid_ = false, stale_body_.assign(bodies_.size(), 0), moved_.assign(bodies_.size(), 0), to_place_.clear();
}

std::string System::mesh_signature() const {
  std::string s;
  for (const auto& b : meshes_.bodies()) s += b.name() + " " + std::to_string(b.triangles()) + "\n";
  return s;
}

void System::save(StateArchive& a, const std::string& k) const {
  a.put(k + "clock", std::vector<double>{time_, s_.skin, rmax_, s_.dt});
  a.put(k + "counts", std::vector<int64_t>{steps_, rebuilds_, lost_, need_rebuild_, forces_valid_,
                                           static_cast<int64_t>(n_forced_), static_cast<int64_t>(wall_contacts_),
                                           hist_stride_, static_cast<int64_t>(walls_.size())});
  p_.save(a, k + "particles/");
  grid_.save(a, k + "grid/");
  a.put(k + "cell_of_slot", std::vector<int32_t>(cell_of_slot_.begin(), cell_of_slot_.end()));
  a.put(k + "cell_start", cell_start_);
  a.put(k + "x_at_build", x_at_build_);
  std::vector<Vec3> wl;
  for (const auto& l : wall_loads_) wl.push_back(l.force), wl.push_back(l.torque);
  a.put(k + "wall_loads", wl);
  nl_.save(a, k + "neighbors/");
  bonds_.compact_retired();  // (a checkpoint holds intact bonds only)
  bonds_.save(a, k + "bonds/", model_);
  a.put(k + "energy", std::vector<double>{energy_.boundary_work, energy_.dissipated, energy_.released, energy_.stored});
  a.put_text(k + "mesh_signature", mesh_signature());
  a.put_text(k + "history_layout", model_.history_layout());
  meshes_.save(a, k + "meshes/");
}

namespace {

// A checkpoint's arrays must fit together before any loop indexes with them: a damaged or edited
// file (the checksum catches accidents, not edits) is refused, naming what does not fit, rather
// than read out of bounds.
void check_structure(const StateArchive& a, const Particles& p, size_t materials, const NeighborList& nl,
                     const BondList& b) {
  const size_t n = p.x.size();
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw mismatch(a, "damaged: " + what + " (" + std::to_string(n) + " particles)");
  };
  for (const auto* v : {&p.v, &p.w, &p.f, &p.t, &p.f_ext}) need(v->size() == n, "a particle vector has another length");
  for (const auto* v : {&p.r, &p.m, &p.inv_m, &p.inv_i}) need(v->size() == n, "a particle value has another length");
  need(p.mat.size() == n && p.id.size() == n && p.wall_mask.size() == n, "material, id or wall mask of another length");
  need(p.wall_stride >= 0 && p.wall_hist.size() == n * static_cast<size_t>(p.wall_stride), "wall history of another length");
  need(p.mesh_stride >= 0 && (p.mesh_stride == 0 || p.mesh_hist.size() == n * static_cast<size_t>(p.mesh_stride)),
       "mesh history of another length");
  for (size_t i = 0; i < n; ++i) {
    need(p.mat[i] >= 0 && static_cast<size_t>(p.mat[i]) < materials,
         "particle " + std::to_string(i) + " has material " + std::to_string(p.mat[i]) + ", the scenario " + std::to_string(materials));
    need(p.r[i] > 0 && std::isfinite(p.r[i]) && std::isfinite(p.x[i].squaredNorm()), "particle " + std::to_string(i) +
                                                                                      " has a radius <= 0 or a position not finite");
  }
  if (!nl.offsets.empty()) {
    need(nl.offsets.size() == n + 1 && nl.offsets.back() == nl.partner.size(), "neighbour rows do not match the particles");
    for (size_t i = 0; i < n; ++i) need(nl.offsets[i] <= nl.offsets[i + 1], "neighbour rows out of order");
    for (uint32_t j : nl.partner) need(j < n, "a neighbour beyond the particles");
    need(nl.touch.size() == nl.partner.size() && nl.hist.size() == nl.partner.size() * static_cast<size_t>(nl.stride),
         "neighbour history of another length");
  }
  need(b.sj.size() == b.si.size(), "bond ends of other lengths");
  for (size_t k = 0; k < b.si.size(); ++k) need(b.si[k] < n && b.sj[k] < n, "a bond to a particle beyond the particles");
}

}  // namespace

std::vector<std::string> System::load(const StateArchive& a, const std::string& k) {
  std::vector<std::string> notes;
  std::vector<double> clock;
  std::vector<int64_t> c;
  a.get(k + "clock", clock), a.get(k + "counts", c);
  const int old_stride = static_cast<int>(c.at(7));
  if (old_stride != hist_stride_ || (a.has(k + "history_layout") && a.get_text(k + "history_layout") != model_.history_layout())) {
    const std::string why = a.has(k + "history_layout") && old_stride <= hist_stride_
                                ? layout_problem(a.get_text(k + "history_layout"), model_.history_layout())
                                : "its contact laws keep " + std::to_string(old_stride) + " history values per contact, this scenario's keep " +
                                      std::to_string(hist_stride_);
    if (!why.empty())
      throw mismatch(a, why + ": continue only with the same effects, or with extras added (parameter values may differ)");
    notes.push_back("contact history widened from " + std::to_string(old_stride) + " to " + std::to_string(hist_stride_) +
                    " values: the added extras start from zero history");
  }
  if (c.at(8) != static_cast<int64_t>(walls_.size()))
    throw mismatch(a, "it has " + std::to_string(c.at(8)) + " planar walls, this scenario " +
                      std::to_string(walls_.size()));
  if (clock.at(3) != s_.dt)
    notes.push_back("time step changed from " + std::to_string(clock[3]) + " s to " + std::to_string(s_.dt) + " s");
  time_ = clock.at(0), s_.skin = clock.at(1), rmax_ = clock.at(2);
  steps_ = c.at(0), rebuilds_ = c.at(1), lost_ = c.at(2), need_rebuild_ = c.at(3), forces_valid_ = c.at(4);
  n_forced_ = static_cast<size_t>(c.at(5)), wall_contacts_ = static_cast<size_t>(c.at(6));
  p_.load(a, k + "particles/");
  grid_.load(a, k + "grid/");
  std::vector<int32_t> cs;
  a.get(k + "cell_of_slot", cs);
  cell_of_slot_.assign(cs.begin(), cs.end());
  a.get(k + "cell_start", cell_start_);
  a.get(k + "x_at_build", x_at_build_);
  std::vector<Vec3> wl;
  a.get(k + "wall_loads", wl);
  wall_loads_.resize(wl.size() / 2);
  for (size_t w = 0; w < wall_loads_.size(); ++w) wall_loads_[w] = {wl[2 * w], wl[2 * w + 1]};
  nl_.load(a, k + "neighbors/");
  if (old_stride != hist_stride_) {  // layouts checked above: old slots first, the added extras' zero
    nl_.hist = widen(nl_.hist, nl_.partner.size(), old_stride, hist_stride_);
    nl_.stride = hist_stride_;
    p_.wall_hist = widen(p_.wall_hist, p_.size() * walls_.size(), old_stride, hist_stride_);
    p_.wall_stride = hist_stride_ * static_cast<int>(walls_.size());
    p_.mesh_hist = widen(p_.mesh_hist, p_.mesh_stride ? p_.mesh_hist.size() / MeshWalls::slot_size(old_stride) : 0,
                         MeshWalls::slot_size(old_stride), MeshWalls::slot_size(hist_stride_));
    p_.mesh_stride = meshes_.empty() ? 0 : MeshWalls::stride(hist_stride_);
  }
  bonds_.load(a, k + "bonds/", model_);
  check_structure(a, p_, model_.materials().size(), nl_, bonds_);
  find_wall_candidates(false);  // from x_at_build, as the build made them
  blocks_for_ = 0;              // thread blocks from the loaded list
  std::vector<double> e;
  a.get(k + "energy", e);
  energy_ = {e.at(0), e.at(1), e.at(2), e.at(3)};
  if (a.get_text(k + "mesh_signature") == mesh_signature()) {
    meshes_.load(a, k + "meshes/");
  } else {
    // Other mesh bodies (a what-if with another tool): the soil is kept, contacts with the old
    // bodies are forgotten, and the next step rebuilds the search.
    p_.set_mesh_stride(p_.mesh_stride);
    need_rebuild_ = true;
    forces_valid_ = false;
    notes.push_back("mesh bodies differ from the checkpoint's (" + a.get_text(k + "mesh_signature") +
                    "): their contacts start anew");
  }
  return notes;
}

void Factory::save(StateArchive& a, const std::string& k) const {
  a.put(k + "counts", std::vector<int64_t>{inserted_, failed_, done_, static_cast<int64_t>(rng_.state())});
  a.put(k + "sums", std::vector<double>{inserted_mass_, next_time_});
  if (s_.radius.psd && !report_.count.empty()) {
    a.put(k + "psd_count", std::vector<int64_t>(report_.count.begin(), report_.count.end()));
    a.put(k + "psd_mass", report_.mass);
  }
}

void Factory::load(const StateArchive& a, const std::string& k) {
  std::vector<int64_t> c;
  std::vector<double> s;
  a.get(k + "counts", c), a.get(k + "sums", s);
  inserted_ = c.at(0), failed_ = c.at(1), done_ = c.at(2), rng_.set_state(static_cast<uint64_t>(c.at(3)));
  inserted_mass_ = s.at(0), next_time_ = s.at(1);
  // The size report (absent in checkpoints without a size distribution, or of another one: a
  // continuation then reports only what it inserts itself).
  report_ = SizeReport();
  if (s_.radius.psd && a.has(k + "psd_count")) {
    std::vector<int64_t> cnt;
    std::vector<double> m;
    a.get(k + "psd_count", cnt), a.get(k + "psd_mass", m);
    if (cnt.size() == s_.radius.psd->bins().size() && m.size() == cnt.size()) {
      report_.target = s_.radius.psd->bins();
      report_.count.assign(cnt.begin(), cnt.end());
      report_.mass = m;
    }
  }
}

void Sensor::save(StateArchive& a, const std::string& k) const {
  a.put_double(k + "next", next_);
  a.put_text(k + "type", s_.type);
  save_extra(a, k);
}

void Sensor::load(const StateArchive& a, const std::string& k) {
  if (a.get_text(k + "type") != s_.type)
    throw mismatch(a, "sensor '" + s_.name + "' is of type " + a.get_text(k + "type") + " there, " + s_.type + " here");
  next_ = a.get_double(k + "next");
  load_extra(a, k);
}

}  // namespace dibble::dem
