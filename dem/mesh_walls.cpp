#include "mesh_walls.h"

#include <algorithm>
#include <cmath>

namespace dibble::dem {

const MeshBody* MeshWalls::find(const std::string& name) const {
  for (const auto& b : bodies_)
    if (b.name() == name) return &b;
  return nullptr;
}

static bool same_grid(const CellGrid& a, const CellGrid& b) {
  return a.h == b.h && a.nx == b.nx && a.ny == b.ny && a.nz == b.nz && a.lo == b.lo;
}

MeshWalls::TriGeom MeshWalls::make_geom(const MeshBody& body, size_t t, const Vec3& a, const Vec3& b,
                                        const Vec3& c, const Vec3& n, const Vec3& centroid, double radius) {
  TriGeom g;
  g.centroid = centroid, g.radius = radius, g.n = n, g.a = a, g.b = b, g.c = c;
  const Vec3* P[3] = {&a, &b, &c};
  const auto& scale = body.edge_scale(t);
  const auto& offset = body.edge_offset(t);
  for (int k = 0; k < 3; ++k) g.m[k] = (*P[(k + 1) % 3] - *P[k]).cross(n) * scale[k], g.w[k] = offset[k];
  return g;
}

void MeshWalls::refresh_geometry(size_t b, int threads) {
  const MeshBody& body = bodies_[b];
  const uint32_t first = body_first_[b];
  const long ntri = static_cast<long>(body.triangles());
  body.place(threads);  // here, before the threads read it
  const auto& W = body.world_vertices();
  // Each triangle on its own: the same values on any number of threads.
  const int nt = body.triangles() >= kParallelTriangles ? std::max(1, threads) : 1;
#pragma omp parallel for num_threads(nt) schedule(static) if (nt > 1)
  for (long t = 0; t < ntri; ++t) {
    const auto& tri = body.mesh().tris[t];
    geom_[first + t] = make_geom(body, t, W[tri[0]], W[tri[1]], W[tri[2]], body.world_normal(t),
                                 body.world_centroid(t), body.bounding_radius(t));
  }
  stale_body_[b] = 0, moved_[b] = 0;
}

void MeshWalls::refresh_stale(int threads) {
  for (size_t b = 0; b < stale_body_.size(); ++b)
    if (stale_body_[b]) refresh_geometry(b, threads);
}

bool MeshWalls::update(double t, double drift, const CellGrid& grid, int threads) {
  bool need = binned_.size() != bodies_.size() || !same_grid(grid, grid_);
  if (stale_body_.size() != bodies_.size()) stale_body_.assign(bodies_.size(), 0), moved_.assign(bodies_.size(), 0);
  for (size_t b = 0; b < bodies_.size(); ++b) {
    MeshBody& body = bodies_[b];
    body.move_to(t, threads);
    need |= b < binned_on_.size() && bool(binned_on_[b]) != body.contacts();  // switched on or off
    if (need || body.motion().kind == MeshMotion::Kind::Fixed) continue;
    // Its geometry: all of it now while there are no near lists; else the triangles near a
    // particle, placed by the force evaluation's threads (list_placing, place_listed).
    if (!wanted_valid_) refresh_geometry(b, threads);
    else stale_body_[b] = 1, moved_[b] = 1;
    need = drifted(b, drift);
  }
  return need;
}

void MeshWalls::list_placing() {
  to_place_.clear();
  for (size_t b = 0; b < moved_.size(); ++b) {
    if (!moved_[b]) continue;
    const uint32_t first = body_first_[b], ntri = static_cast<uint32_t>(bodies_[b].triangles());
    const auto lo = std::lower_bound(wanted_.begin(), wanted_.end(), first);
    const auto hi = std::lower_bound(lo, wanted_.end(), first + ntri);
    to_place_.insert(to_place_.end(), lo, hi);
    stale_body_[b] = static_cast<uint32_t>(hi - lo) < ntri;  // the rest stays where it was
    moved_[b] = 0;
  }
}

void MeshWalls::place_listed(int part, int parts) {
  // Each triangle on its own (MeshBody::placed_triangle: the values of the placed mesh), so the
  // same values whichever part places it.
  const size_t n = to_place_.size();
  for (size_t k = n * part / parts; k < n * (part + 1) / parts; ++k) {
    const uint32_t g = to_place_[k];
    const MeshBody& body = bodies_[tri_body_[g]];
    const uint32_t t = tri_local_[g];
    const MeshBody::PlacedTriangle p = body.placed_triangle(t);
    geom_[g] = make_geom(body, t, p.a, p.b, p.c, p.n, p.centroid, body.bounding_radius(t));
  }
}

bool MeshWalls::drifted(size_t b, double drift) const {
  const MeshBody& body = bodies_[b];
  // Surely not, without placing the body: the bound of every vertex's displacement since binning
  // (MeshBody::max_displacement_since) is within the drift by more than the round-off of either
  // computation (a relative 1e-9, and 1e-12 of the positions' size), so the answer is the exact
  // test's below. A translating mesh (the dense benchmark's punch) is decided here at every step
  // but the one that bins it again.
  if (b < binned_x_.size()) {
    const double bound = body.max_displacement_since(binned_x_[b], binned_q_[b]);
    const double slack = 1e-9 * drift + 1e-12 * (body.position().norm() + binned_x_[b].norm() + bound);
    if (bound + slack < drift) return false;
  }
  const double lim2 = drift * drift;
  const auto& W = body.world_vertices();
  for (size_t k = 0; k < W.size(); ++k)
    if ((W[k] - binned_[b][k]).squaredNorm() > lim2) return true;
  return false;
}

void MeshWalls::bin(const CellGrid& grid, double margin, int threads) {
  grid_ = grid;
  tri_body_.clear();
  tri_local_.clear();
  body_first_.clear();
  binned_.clear();
  binned_x_.clear(), binned_q_.clear();
  binned_on_.clear();
  for (uint32_t b = 0; b < bodies_.size(); ++b) {
    binned_on_.push_back(bodies_[b].contacts());
    body_first_.push_back(static_cast<uint32_t>(tri_body_.size()));
    for (uint32_t t = 0; t < bodies_[b].triangles(); ++t) tri_body_.push_back(b), tri_local_.push_back(t);
    bodies_[b].place(threads);
    binned_.push_back(bodies_[b].world_vertices());
    binned_x_.push_back(bodies_[b].position()), binned_q_.push_back(bodies_[b].orientation());
  }
  geom_.resize(tri_body_.size());
  wanted_valid_ = false;  // the global indices may change; near() lists them again
  stale_body_.assign(bodies_.size(), 0), moved_.assign(bodies_.size(), 0), to_place_.clear();
  for (size_t b = 0; b < bodies_.size(); ++b) refresh_geometry(b, threads);
  // A triangle goes to every cell whose centre is within margin + half the cell diagonal of it:
  // then a sphere centre anywhere in the cell within `margin` of the triangle finds it.
  const double reach = margin + 0.5 * std::sqrt(3.0) * grid.h, reach2 = reach * reach;
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  // (cell, triangle) for each triangle's cells, triangles in order. A moving mesh is binned again
  // every few dozen steps (the dense benchmark's punch: every 44), serially the other thread
  // waited: each thread takes a contiguous range of triangles and the ranges are joined in order,
  // so the bins are those of one thread.
  const uint32_t ntri = static_cast<uint32_t>(tri_body_.size());
  const int nt = ntri >= kParallelTriangles ? std::max(1, threads) : 1;
  bin_part_.resize(nt);
#pragma omp parallel for num_threads(nt) schedule(static, 1) if (nt > 1)
  for (int part = 0; part < nt; ++part) {
    // The part's vector as a local object while it grows (its buffer swapped in and back out):
    // the vectors of bin_part_ lie side by side, so two threads pushing into them wrote one cache
    // line's begin/end pointers in turn, and binning on two threads took longer than on one.
    std::vector<std::pair<uint32_t, uint32_t>> items;
    items.swap(bin_part_[part]);
    items.clear();
    for (uint32_t g = uint32_t(uint64_t(ntri) * part / nt); g < uint32_t(uint64_t(ntri) * (part + 1) / nt); ++g) {
      const MeshBody& body = bodies_[tri_body_[g]];
      if (!body.contacts()) continue;  // in no cell: no particle finds it
      const auto& tri = body.mesh().tris[tri_local_[g]];
      const auto& W = body.world_vertices();
      const Vec3 a = W[tri[0]], b = W[tri[1]], c = W[tri[2]];
      const Vec3 lo = a.cwiseMin(b).cwiseMin(c).array() - margin, hi = a.cwiseMax(b).cwiseMax(c).array() + margin;
      // Most cells are decided by the triangle's bounding sphere (centroid q, radius rb), with the
      // exact test left for the shell between: the distance to the triangle lies within
      // [|x - q| - rb, |x - q|], so |x - q| <= reach puts x in and |x - q| > reach + rb leaves it
      // out. Each bound is taken a relative 1e-9 inside its own side, far beyond the round-off of
      // either computation, so the bins are those of the exact test alone (MeshWalls.BinsAreThe
      // ExactTestsCells), at a fraction of its calls (binning was 1.6 ms for the dense
      // benchmark's 2,832-triangle punch, rebinned every 44 steps).
      const Vec3 q = body.world_centroid(tri_local_[g]);
      const double rb = body.bounding_radius(tri_local_[g]);
      const double surely_in = reach2 * (1.0 - 1e-9), surely_out = (reach + rb) * (reach + rb) * (1.0 + 1e-9);
      int i0[3], i1[3];
      for (int d = 0; d < 3; ++d) {
        i0[d] = std::clamp(static_cast<int>(std::floor((lo[d] - grid.lo[d]) / grid.h)), 0, n[d] - 1);
        i1[d] = std::clamp(static_cast<int>(std::floor((hi[d] - grid.lo[d]) / grid.h)), 0, n[d] - 1);
      }
      for (int iz = i0[2]; iz <= i1[2]; ++iz)
        for (int iy = i0[1]; iy <= i1[1]; ++iy)
          for (int ix = i0[0]; ix <= i1[0]; ++ix) {
            const Vec3 centre = grid.lo + grid.h * Vec3(ix + 0.5, iy + 0.5, iz + 0.5);
            const double to_q = (centre - q).squaredNorm();
            if (to_q > surely_out) continue;
            if (to_q <= surely_in || closest_on_triangle(centre, a, b, c).dist2 <= reach2)
              items.push_back({static_cast<uint32_t>((iz * grid.ny + iy) * grid.nx + ix), g});
          }
    }
    bin_part_[part].swap(items);
  }
  cell_start_.assign(grid.ncells() + 1, 0);
  size_t total = 0;
  for (const auto& items : bin_part_) {
    total += items.size();
    for (auto [cell, g] : items) ++cell_start_[cell + 1];
  }
  for (int k = 0; k < grid.ncells(); ++k) cell_start_[k + 1] += cell_start_[k];
  cell_items_.resize(total);
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (const auto& items : bin_part_)
    for (auto [cell, g] : items) cell_items_[fill[cell]++] = g;
  near_stale_ = true;
}

void MeshWalls::near(const Particles& p, const std::vector<Vec3>& x_ref, double skin, long generation, int threads) {
  const size_t n = p.size();
  const bool from_ref = x_ref.size() == n;
  if (!near_stale_ && from_ref && generation == near_generation_ && near_start_.size() == n + 1) return;
  refresh_stale(threads);  // the search below reads every binned triangle's present bounding sphere
  near_start_.assign(n + 1, 0);
  // Each thread lists the triangles near a contiguous range of slots; the ranges are joined in
  // slot order, so the lists are those of one thread (the contacts' order, and bits, do not
  // depend on the thread count).
  const int nt = std::max(1, threads);
  if (static_cast<int>(near_part_.size()) < nt) near_part_.resize(nt);
  std::vector<size_t> from(nt + 1);
  for (int t = 0; t <= nt; ++t) from[t] = n * static_cast<size_t>(t) / static_cast<size_t>(nt);
#pragma omp parallel for num_threads(nt) schedule(static, 1)
  for (int t = 0; t < nt; ++t) {
    std::vector<uint32_t> items;  // a local object while it grows, as in bin()
    items.swap(near_part_[t]);
    items.clear();
    for (size_t i = from[t]; i < from[t + 1]; ++i) {
      const Vec3& x = from_ref ? x_ref[i] : p.x[i];
      const double reach = p.r[i] + skin;
      const int cell = grid_.cell_of(x);
      for (uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {  // in the bins' order
        const uint32_t g = cell_items_[k];
        // Out of reach of the present bounding sphere by more than the skin: then also of the binned
        // triangle (within skin/2 of the present one), and the exact test below is spared.
        const double far = reach + geom_[g].radius + skin;
        if ((x - geom_[g].centroid).squaredNorm() >= far * far) continue;
        const auto& W = binned_[tri_body_[g]];
        const auto& tri = bodies_[tri_body_[g]].mesh().tris[tri_local_[g]];
        if (closest_on_triangle(x, W[tri[0]], W[tri[1]], W[tri[2]]).dist2 < reach * reach) items.push_back(g);
      }
      near_start_[i + 1] = static_cast<uint32_t>(items.size());  // within the range, for now
    }
    near_part_[t].swap(items);
  }
  size_t total = 0;
  for (int t = 0; t < nt; ++t) {
    for (size_t i = from[t]; i < from[t + 1]; ++i) near_start_[i + 1] += static_cast<uint32_t>(total);
    total += near_part_[t].size();
  }
  near_items_.resize(total);
  for (int t = 0, at = 0; t < nt; at += static_cast<int>(near_part_[t].size()), ++t)
    std::copy(near_part_[t].begin(), near_part_[t].end(), near_items_.begin() + at);
  // Built from the present positions (no x_ref for every slot): good for this evaluation only
  // (a particle then within skin/2 of where it is, and of x_ref at the next rebuild, is not).
  near_stale_ = !from_ref;
  near_generation_ = generation;
  std::vector<uint8_t> listed(geom_.size(), 0);
  for (uint32_t g : near_items_) listed[g] = 1;
  wanted_.clear();
  for (uint32_t g = 0; g < listed.size(); ++g)
    if (listed[g]) wanted_.push_back(g);
  wanted_valid_ = true;
}

void MeshWalls::reset(Acc& a) const {
  a.load.assign(bodies_.size(), BodyLoad{});
  if (a.tri_f.size() != tri_body_.size()) a.tri_f.assign(tri_body_.size(), Vec3::Zero());
  a.touched.clear();
  a.contacts = a.overflow = 0;
  a.work = a.dissipated = a.stored = 0;
  a.batch->lanes.count = 0;
}

// Keeps the candidates that are real contacts; see the header.
void MeshWalls::resolve(Acc& acc) const {
  acc.accepted.clear();
  for (size_t a = 0; a < acc.cand.size(); ++a) {
    const Candidate& c = acc.cand[a];
    if (c.feature == TriFeature::Face) {
      acc.accepted.push_back(static_cast<int>(a));
      continue;
    }
    const TriMesh& m = bodies_[c.body].mesh();
    const bool edge = c.feature == TriFeature::Edge;
    const auto& start = edge ? m.edge_tri_start : m.vert_tri_start;
    const auto& list = edge ? m.edge_tris : m.vert_tris;
    const uint32_t sharing = start[c.fid + 1] - start[c.fid];
    if (c.tri != list[start[c.fid]]) continue;  // reported once, by the first triangle sharing it
    uint32_t agree = 0;
    for (size_t b = 0; b < acc.cand.size(); ++b)
      agree += acc.cand[b].body == c.body && acc.cand[b].feature == c.feature && acc.cand[b].fid == c.fid;
    if (agree == sharing) acc.accepted.push_back(static_cast<int>(a));
  }
}

void MeshWalls::particle(size_t i, Particles& p, const models::ContactModel& model, int hs, double dt, Vec3* F,
                         Vec3* T, Acc& acc) const {
  const int ss = slot_size(hs);
  double* slots = p.mesh_hist.data() + i * p.mesh_stride;
  const Vec3 x = p.x[i];
  const double r = p.r[i];
  const uint32_t k0 = near_start_[i], k1 = near_start_[i + 1];
  if (k0 == k1 && p.mesh_contacts[i] == 0) return;  // nothing near, nothing to forget

  acc.cand.clear();
  for (uint32_t k = k0; k < k1; ++k) {
    const uint32_t g = near_items_[k];
    const TriGeom& tg = geom_[g];
    // Cheap rejections first: the triangle's plane, then its bounding sphere, are out of reach.
    const Vec3 dc = x - tg.centroid;
    const double h = dc.dot(tg.n);
    if (h * h >= r * r) continue;
    const double reach = r + tg.radius;
    if (dc.squaredNorm() >= reach * reach) continue;
    // Then the edges' planes (through an edge, normal to the triangle): beyond edge k by s > 0,
    // the triangle is at least sqrt(h^2 + s^2) away. The margin of 1e-9 leaves every pair that
    // closest_on_triangle's round-off could put in reach to it: the same contacts, to the bit.
    double s = dc.dot(tg.m[0]) - tg.w[0];
    s = std::max(s, dc.dot(tg.m[1]) - tg.w[1]);
    s = std::max(s, dc.dot(tg.m[2]) - tg.w[2]);
    if (s > 0 && h * h + s * s >= r * r * (1.0 + 1e-9)) continue;
    const TriClosest cl = closest_on_triangle(x, tg.a, tg.b, tg.c);
    if (cl.dist2 >= r * r) continue;
    const uint32_t b = tri_body_[g], t = tri_local_[g];
    const MeshBody& body = bodies_[b];
    const auto& tri = body.mesh().tris[t];
    uint32_t fid = t;
    if (cl.feature == TriFeature::Edge) fid = body.mesh().tri_edges[t][cl.index];
    else if (cl.feature == TriFeature::Vertex) fid = tri[cl.index];
    acc.cand.push_back({b, t, cl.q, cl.dist2, cl.feature, fid});
  }
  resolve(acc);

  bool used[kSlots] = {};
  double spare[64];
  for (int a : acc.accepted) {
    const Candidate& c = acc.cand[a];
    const MeshBody& body = bodies_[c.body];
    const double dist = std::sqrt(c.d2);
    // (The triangle's normal from its geometry, placed this step: the body itself may not be.)
    const Vec3 n = dist > 1e-12 * r ? Vec3((x - c.q) / dist) : geom_[body_first_[c.body] + c.tri].n;
    // The slot of this body whose last normal is closest (within 60 degrees), else a free one.
    int slot = -1;
    double best = 0.5;
    for (int s = 0; s < kSlots; ++s) {
      const double* sl = slots + s * ss;
      if (used[s] || sl[0] != c.body + 1.0) continue;
      const double dn = n.x() * sl[1] + n.y() * sl[2] + n.z() * sl[3];
      if (dn > best) best = dn, slot = s;
    }
    if (slot < 0)
      for (int s = 0; s < kSlots; ++s)
        if (!used[s] && slots[s * ss] == 0) {
          slot = s;
          std::fill(slots + s * ss, slots + (s + 1) * ss, 0.0);
          break;
        }
    const Contact cc{static_cast<uint32_t>(i), c.body, c.tri, c.fid, c.feature, dist, n, c.q};
    const models::PairLaw* law = model.law(p.mat[i], body.material());
    // With a lane form and no energy bookkeeping the contact waits in the batch; otherwise it is
    // evaluated now, after the contacts before it.
    Batch& B = *acc.batch;
    const bool lanes = law->has_lanes() && !energy_;
    if (B.lanes.count > 0 && (!lanes || B.lanes.count == Batch::kMax || law != B.law)) flush(acc, p, dt, F, T);
    double* hist = lanes ? B.spare[B.lanes.count] : spare;
    if (slot >= 0) {
      used[slot] = true;
      double* sl = slots + slot * ss;
      sl[0] = c.body + 1.0, sl[1] = n.x(), sl[2] = n.y(), sl[3] = n.z();
      hist = sl + 4;
    } else {  // more simultaneous contacts than slots: this one runs without memory
      ++acc.overflow;
      std::fill(hist, hist + std::min(hs, 64), 0.0);
    }
    // The wall is rigid with infinite mass (R* = r_i, m* = m_i); contact point on the surface.
    models::ContactInput in;
    in.n = n;
    in.delta = r - dist;
    in.r_eff = r;
    in.m_eff = p.m[i];
    in.roll_inertia = 1.4 * p.m[i] * r * r;
    in.v_rel = p.v[i] + p.w[i].cross(-dist * n) - body.velocity_at(c.q);
    in.w_rel = p.w[i] - body.angular_velocity();
    in.dt = dt;
    in.energy = energy_;
    if (lanes) {
      const int k = models::push_lane(B.lanes, in);
      B.law = law;
      B.pending[k] = cc;
      B.hist[k] = hist;
      continue;
    }
    models::ContactOutput out;
    law->apply(in, out, hist);
    add_loads(cc, out, p, dt, F, T, acc);
  }
  uint8_t in_use = 0;
  for (int s = 0; s < kSlots; ++s) {  // contacts that ended: forget their springs
    if (!used[s] && slots[s * ss] != 0) std::fill(slots + s * ss, slots + (s + 1) * ss, 0.0);
    in_use += used[s];
  }
  p.mesh_contacts[i] = in_use;
}

void MeshWalls::flush(Acc& acc, const Particles& p, double dt, Vec3* F, Vec3* T) const {
  Batch& B = *acc.batch;
  models::ContactLanes& L = B.lanes;
  if (L.count == 0) return;
  L.dt = dt;
  L.zero_outputs();
  B.law->apply_lanes(L, B.hist);
  for (int k = 0; k < L.count; ++k) add_loads(B.pending[k], models::lane_output(L, k), p, dt, F, T, acc);
  L.count = 0;
}

void MeshWalls::add_loads(const Contact& c, const models::ContactOutput& out, const Particles& p, double dt, Vec3* F,
                          Vec3* T, Acc& acc) const {
  const MeshBody& body = bodies_[c.body];
  const size_t i = c.i;
  const Vec3& n = c.n;
  const double dist = c.dist;
  const Vec3& cp = c.cp;
  const Vec3 fi = out.fn * n + out.ft;
  F[i] += fi;
  T[i] += (-dist * n).cross(out.ft) + out.torque;
  // Energy: the body's work on the particle (force at the contact point's velocity, couple at the
  // body's rotation), and what the contact stores and dissipates.
  if (energy_) {
    acc.work += (fi.dot(body.velocity_at(cp)) + out.torque.dot(body.angular_velocity())) * dt;
    acc.dissipated += out.dissipated;
    acc.stored += out.stored;
  }
  // Reaction on the body: force, and torque about its reference point including the
  // rolling-resistance couple (Newton's third law for the couple as well).
  BodyLoad& L = acc.load[c.body];
  L.force -= fi;
  L.torque += (cp - body.position()).cross(-fi) - out.torque;
  ++acc.contacts;
  // Per-triangle force: a face contact loads its triangle; an edge or corner contact is shared
  // equally by the triangles that meet there.
  const TriMesh& m = body.mesh();
  const uint32_t base = body_first_[c.body];
  auto add = [&](uint32_t t, const Vec3& f) {
    Vec3& slot_f = acc.tri_f[base + t];
    if (slot_f.isZero(0)) acc.touched.push_back(base + t);
    slot_f += f;
  };
  if (c.feature == TriFeature::Face) {
    add(c.tri, -fi);
  } else {
    const bool edge = c.feature == TriFeature::Edge;
    const auto& start = edge ? m.edge_tri_start : m.vert_tri_start;
    const auto& list = edge ? m.edge_tris : m.vert_tris;
    const double share = 1.0 / (start[c.fid + 1] - start[c.fid]);
    for (uint32_t k = start[c.fid]; k < start[c.fid + 1]; ++k) add(list[k], -share * fi);
  }
}

void MeshWalls::reduce(std::vector<Acc>& accs) {
  for (uint32_t g : last_touched_) bodies_[tri_body_[g]].tri_force[tri_local_[g]].setZero();
  last_touched_.clear();
  contacts_ = 0;
  for (auto& b : bodies_) b.load = BodyLoad{};
  step_work_ = step_dissipated_ = step_stored_ = 0;
  for (auto& a : accs) {
    step_work_ += a.work, step_dissipated_ += a.dissipated, step_stored_ += a.stored;
    contacts_ += a.contacts;
    overflow_ += static_cast<long>(a.overflow);
    for (size_t b = 0; b < bodies_.size() && b < a.load.size(); ++b)
      bodies_[b].load.force += a.load[b].force, bodies_[b].load.torque += a.load[b].torque;
    for (uint32_t g : a.touched) {
      MeshBody& body = bodies_[tri_body_[g]];
      body.tri_force[tri_local_[g]] += a.tri_f[g];
      body.tri_force_total[tri_local_[g]] += a.tri_f[g];
      a.tri_f[g].setZero();
      last_touched_.push_back(g);
    }
  }
  for (auto& b : bodies_) {
    b.load_total.force += b.load.force;
    b.load_total.torque += b.load.torque;
    ++b.steps_total;
  }
}

}  // namespace dibble::dem
