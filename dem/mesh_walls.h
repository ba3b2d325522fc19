#pragma once
// Particle contacts with the triangles of rigid mesh bodies.
//
// One contact per physical contact. For every triangle of a body within reach, the closest point
// and its feature (face, edge, corner) are found (tri_closest.h). A face point is a contact. A
// point on an edge or a corner is a contact only if every triangle sharing that edge or corner
// finds the same feature closest: then it is a local minimum of the distance to the whole
// surface. Otherwise some triangle's own face or edge is closer, and that one is the contact.
// This gives: one contact when a sphere rolls over a shared edge or vertex of a flat or convex
// surface (no double force), two contacts in a concave crease (one per face), and a force that
// is continuous from triangle to triangle (the distance to a flat surface does not change).
// Meshes must be conforming (no T-junctions); trimesh.h welds coincident vertices.
//
// Contact history (tangential and rolling springs) is kept per particle in a few slots, each
// tagged with its body and the last contact normal. A contact takes over the slot of the same
// body whose normal is closest (within 60 degrees), so the spring carries over while the contact
// slides from triangle to triangle or around an edge, and the two contacts in a crease keep
// their own springs.
//
// Broadphase: the triangles are binned into the particles' cell grid with a margin of
// r_max + skin, and re-binned when a body has moved more than half the skin since. From the bins,
// each particle keeps a near list: the triangles within r + skin of where it was at the last
// neighbour build, in their binned place (near()). Particles stay within skin/2 of that place
// until the next build, triangles within skin/2 of theirs until the next binning (every point of a
// rigidly moved triangle moves at most as far as its farthest corner), so a triangle left out is
// at least r away: no contact. The list holds the triangles in the bins' order, so a particle's
// candidates, and so its results, are those of a search of its whole cell, bit for bit; the step
// tests 0-4 triangles a particle instead of the 5-15 of its cell (a shear box of 3 mm particles).
#include <memory>
#include <utility>
#include <vector>

#include "contact_law.h"
#include "mesh_body.h"
#include "neighbor.h"
#include "particles.h"
#include "tri_closest.h"

namespace dibble::dem {

class MeshWalls {
 public:
  static constexpr int kSlots = 6;  // mesh contacts remembered per particle
  static int slot_size(int hist_stride) { return 4 + hist_stride; }  // tag, normal (3), history
  static int stride(int hist_stride) { return kSlots * slot_size(hist_stride); }

  std::vector<MeshBody>& bodies() { return bodies_; }
  const std::vector<MeshBody>& bodies() const { return bodies_; }
  bool empty() const { return bodies_.empty(); }
  size_t triangles() const { return tri_body_.size(); }
  const MeshBody* find(const std::string& name) const;

  // Moves the prescribed bodies to time t. Returns true when the triangles must be re-binned:
  // a body moved more than `drift` since binning, bodies were added, or the grid changed.
  bool update(double t, double drift, const CellGrid& grid, int threads = 1);
  void bin(const CellGrid& grid, double margin, int threads = 1);
  // The bins (CSR over the grid's cells: the global triangles near each), for tests.
  const std::vector<uint32_t>& bin_start() const { return cell_start_; }
  const std::vector<uint32_t>& bin_items() const { return cell_items_; }
  // Makes the near lists current: rebuilt when the bins changed, the particles were rebuilt
  // (generation: System's rebuild count) or checkpoint-loaded. x_ref: the positions at the
  // neighbour build; with fewer of them than particles (particles added and no rebuild yet) the
  // lists are built from the present positions and serve this evaluation only. `threads` share the
  // work; the lists do not depend on their number.
  void near(const Particles& p, const std::vector<Vec3>& x_ref, double skin, long generation, int threads = 1);
  // A moving body's contact geometry after update(): bin() and near() place all of it when they
  // run; otherwise list_placing() (after near()) lists the triangles near a particle of each body
  // moved since, and place_listed(part, parts) places part `part` of that list, so the threads of
  // the force evaluation share it (the geometry another core reads next: placed on one thread
  // while the other waited, the punch's 600 triangles cost 33 us a step against 13 on one thread
  // alone). Every part must be placed before particle() runs.
  void list_placing();
  size_t placing() const { return to_place_.size(); }
  void place_listed(int part = 0, int parts = 1);

  // Per-thread scratch and load sums.
  struct Candidate {
    uint32_t body, tri;
    Vec3 q;
    double d2;
    TriFeature feature;
    uint32_t fid;  // global edge or vertex index of the feature (face: the triangle)
  };
  // An accepted contact whose law has been evaluated or waits in the batch: what its loads need.
  struct Contact {
    uint32_t i, body, tri, fid;
    TriFeature feature;
    double dist;  // centre to the contact point on the surface [m]
    Vec3 n, cp;   // normal (surface -> particle), contact point
  };
  // Contacts waiting for their law, one lane each (models/contact_lanes.h): a batch of one pair law
  // with a lane form, evaluated in one call as vector instructions, then added in the order the
  // contacts came, so every sum is that of one contact at a time, bit for bit.
  struct Batch {
    static constexpr int kMax = models::ContactLanes::kMax;
    const models::PairLaw* law = nullptr;
    models::ContactLanes lanes;
    Contact pending[kMax];
    double* hist[kMax];
    double spare[kMax][64];  // the histories of contacts beyond a particle's slots (zeroed each time)
  };
  // One per thread, side by side in a vector: cache-line aligned, so one thread's counters and
  // another's vectors never share a line (written per contact, they did).
  struct alignas(64) Acc {
    std::vector<BodyLoad> load;
    std::vector<Vec3> tri_f;       // by global triangle
    std::vector<uint32_t> touched; // global triangles with force this step
    std::vector<Candidate> cand;
    std::vector<int> accepted;
    size_t contacts = 0, overflow = 0;
    double work = 0, dissipated = 0, stored = 0;  // [J] this step (System::energy)
    std::unique_ptr<Batch> batch = std::make_unique<Batch>();
  };
  void reset(Acc& a) const;
  // All mesh contacts of particle i: forces and torques into F, T; loads into the accumulator.
  // Contacts may wait in acc's batch: call flush(acc, ...) with the same F, T after the last
  // particle, before anything else reads F, T or the accumulator.
  void particle(size_t i, Particles& p, const models::ContactModel& model, int hist_stride, double dt,
                Vec3* F, Vec3* T, Acc& acc) const;
  // Evaluates the waiting contacts' law and adds their loads, in the order they came.
  void flush(Acc& acc, const Particles& p, double dt, Vec3* F, Vec3* T) const;
  // Sums the thread accumulators (in thread order: deterministic) into the bodies' loads.
  void reduce(std::vector<Acc>& accs);
  size_t contacts() const { return contacts_; }
  void set_energy(bool on) { energy_ = on; }  // energy bookkeeping of the contacts (System::energy)
  // Energy of the last evaluation [J]: the bodies' work on the particles over the step, what the
  // contacts dissipated during it, and what their springs store.
  double step_work() const { return step_work_; }
  double step_dissipated() const { return step_dissipated_; }
  double step_stored() const { return step_stored_; }
  long slot_overflows() const { return overflow_; }
  // Checkpoints (checkpoint.cpp): the bodies and the binning, so a continued run finds the same
  // candidates in the same order. load() needs the same bodies (names, triangle counts).
  void save(StateArchive& a, const std::string& key) const;
  void load(const StateArchive& a, const std::string& key);

 private:
  void resolve(Acc& acc) const;
  // One contact's force and torque on the particle, its reaction on the body and its triangles.
  void add_loads(const Contact& c, const models::ContactOutput& out, const Particles& p, double dt, Vec3* F, Vec3* T,
                 Acc& acc) const;
  // The contact geometry of all of one body's triangles at its present pose.
  void refresh_geometry(size_t body, int threads);
  void refresh_stale(int threads);  // every stale body in full
  // Everything the contact search reads about one triangle, contiguous; what the rejections read
  // first, the corners (read by closest_on_triangle only) last.
  struct TriGeom {
    Vec3 centroid;
    double radius;    // bounding radius about the centroid
    Vec3 n;           // unit normal
    Vec3 m[3];        // edge k's outward unit normal in the triangle's plane (edge k: corner k to k + 1)
    double w[3];      // distance of edge k's line from the centroid, (corner k - centroid) . m[k] > 0
    Vec3 a, b, c;     // world corners
  };
  // The geometry of triangle t of body b from its corners, normal, centroid and bounding radius.
  static TriGeom make_geom(const MeshBody& body, size_t t, const Vec3& a, const Vec3& b, const Vec3& c,
                           const Vec3& n, const Vec3& centroid, double radius);
  std::vector<TriGeom> geom_;                                  // by global triangle
  std::vector<MeshBody> bodies_;
  std::vector<uint32_t> tri_body_, tri_local_, body_first_;  // global triangle -> body, local index
  // Whether body b moved more than `drift` since it was binned (at any vertex).
  bool drifted(size_t b, double drift) const;
  std::vector<std::vector<Vec3>> binned_;                     // world vertices when binned
  std::vector<Vec3> binned_x_;                                // each body's pose when binned
  std::vector<Quat> binned_q_;
  std::vector<uint8_t> binned_on_;                            // each body's contacts() when binned
  std::vector<uint32_t> cell_start_, cell_items_;             // CSR: triangles near each cell
  std::vector<uint32_t> near_start_, near_items_;             // CSR: triangles near each particle slot
  std::vector<std::vector<uint32_t>> near_part_;              // near(): each thread's part of near_items_
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> bin_part_;  // bin(): each thread's (cell, triangle) items
  bool near_stale_ = true;
  // The triangles the near lists hold, by global index in order, and whether they are the only
  // ones a moving body's step places (the dense benchmark's punch: up to a third of its 2,832
  // triangles, those the bed reaches).
  std::vector<uint32_t> wanted_;
  bool wanted_valid_ = false;
  // Which bodies hold stale geometry (some triangle not at the present pose), which moved since
  // their geometry was placed, and the triangles the next place_listed() calls place.
  std::vector<uint8_t> stale_body_, moved_;
  std::vector<uint32_t> to_place_;
  long near_generation_ = -1;
  CellGrid grid_;
  std::vector<uint32_t> last_touched_;
  size_t contacts_ = 0;
  long overflow_ = 0;
  double step_work_ = 0, step_dissipated_ = 0, step_stored_ = 0;
  bool energy_ = false;
};

}  // namespace dibble::dem
