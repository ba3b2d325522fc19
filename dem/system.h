#pragma once
// The DEM solver: particles, planar walls, the contact model, neighbour search and the
// velocity-Verlet time integration of translation and rotation.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bonds.h"
#include "contact_law.h"
#include "loop_tuner.h"
#include "mesh_walls.h"
#include "neighbor.h"
#include "particles.h"
#include "walls.h"

namespace dibble::dem {

class StateArchive;

struct SolverSettings {
  double dt = 1e-5;                 // time step [s]
  Vec3 gravity = Vec3(0, 0, -9.81); // [m/s^2]
  Vec3 domain_lo = Vec3(-1, -1, -1), domain_hi = Vec3(1, 1, 1);  // particles leaving it are removed
  double skin = 0;                  // Verlet skin [m]; 0 = 0.5 x smallest radius
  int threads = 1;
  bool sort = true;                 // spatial sort on every rebuild (cache locality)
  double max_bond_omega_dt = 1.5;   // refuse bonds whose stiffness makes dt unstable (bonds.h) ...
  bool force_time_step = false;     // ... unless forced
  bool track_energy = false;        // energy bookkeeping (System::energy): on for an energy sensor; it costs
                                    // about 15 % of the contact loop, so it is off otherwise
};

class System {
 public:
  System(SolverSettings s, models::ContactModel model);

  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  std::vector<PlaneWall>& walls() { return walls_; }
  const std::vector<PlaneWall>& walls() const { return walls_; }
  // Rigid triangle-mesh bodies (mesh_walls.h). Add bodies before the first step (or call
  // invalidate() after adding). A body with MeshMotion::Kind::External is driven from outside:
  // give it its pose at time() with set_state() and call prepare() (the first force evaluation),
  // then before each step() its pose and velocity at time() + dt, the time of the force
  // evaluation that step performs.
  std::vector<MeshBody>& mesh_bodies() { return meshes_.bodies(); }
  const std::vector<MeshBody>& mesh_bodies() const { return meshes_.bodies(); }
  const MeshWalls& meshes() const { return meshes_; }
  const models::ContactModel& model() const { return model_; }
  const SolverSettings& settings() const { return s_; }
  void set_dt(double dt) { s_.dt = dt; }

  // Call after adding/removing particles or walls from outside the step.
  void invalidate() { need_rebuild_ = true; }
  // One velocity-Verlet step of length dt.
  void step();
  // Forces and torques for the current positions (done by step(); calling it between steps
  // advances the contact springs an extra time, so only do so before the first step).
  void compute_forces();
  // Evaluates the forces if no step has done so yet (for sensors before the first step).
  void prepare() {
    if (!forces_valid_) compute_forces();
  }

  double time() const { return time_; }
  void set_time(double t) { time_ = t; }
  long steps() const { return steps_; }
  long rebuilds() const { return rebuilds_; }
  long lost() const { return lost_; }
  const std::vector<WallLoad>& wall_loads() const { return wall_loads_; }
  const NeighborList& neighbors() const { return nl_; }
  // The bonds, without the ones retired since the last rebuild (BondList::retire): the force loop
  // keeps broken bonds in place until then; whoever looks from outside sees them gone (a reference
  // kept across steps sees the retired ones, law null, until bonds() is called again).
  const BondList& bonds() const {
    bonds_.compact_retired();
    return bonds_;
  }
  BondList& bonds() {
    bonds_.compact_retired();
    return bonds_;
  }
  // The broken bonds' events since the last take (no compaction: read every step).
  std::vector<BrokenBond> take_bond_events() { return bonds_.take_events(); }
  bool has_bond_events() const { return !bonds_.events().empty(); }
  size_t bonds_retired() const { return bonds_.retired(); }  // broken, still held until the next rebuild

  // Runs fn(thread, first, last) on the step's threads, each over the slots of its own block, the
  // slots whose positions and velocities it writes in the kick and drift (dem/sensors.cpp's
  // per-step scans). A scan of every particle on one thread between steps put the other thread's
  // lines in its cache, and that thread's next drift waited on each line it wrote: on the planting
  // window its drift took 2.3x the first's and the step 3 % more (docs/benchmarks.md, 2026-12-25
  // evening). `block` numbers the blocks 0 .. threads - 1 in ascending slot order.
  void for_each_block(const std::function<void(int block, size_t first, size_t last)>& fn) const;

  double kinetic_energy() const;       // translational + rotational [J]
  double potential_energy() const;     // gravity: -sum m g . x [J]
  // Energy bookkeeping of the particles. Over any stretch of a run (no particles added or lost):
  //   boundary work = d(kinetic) + d(potential) + d(stored) + dissipated
  // boundary work: what walls and mesh bodies did on the particles (contact force . the wall's
  // velocity at the contact point, couple . its angular velocity, times dt); stored: the contact
  // and bond springs' elastic energy now; dissipated: dashpots, Coulomb sliding, rolling friction
  // (each effect reports its own) plus the energy of broken bonds. Running sums since t = 0.
  struct EnergyBook {
    double boundary_work = 0, dissipated = 0, released = 0;  // [J], cumulative (released: broken bonds)
    double stored = 0;                                       // [J], at the last force evaluation
  };
  const EnergyBook& energy() const { return energy_; }
  void set_track_energy(bool on) { s_.track_energy = on; }
  // The pair loop's way (dem/loop_tuner.h): 0 a branch per listed pair, 1 the touching pairs found
  // first, -1 the faster one, timed on the run (the default). The same results whichever.
  void fix_pair_way(int way) { pair_tuner_.fix(way); }
  // Stability of the contact network as it is now: omega_max dt with omega_max a Gershgorin bound
  // of the highest frequency of the particles (translation and rotation) held by their pair
  // contacts' Hertz normal springs k_n = dF/dd = 2 E* sqrt(R* d) (Johnson 1985, eq. 4.23
  // differentiated) and Mindlin tangential springs k_t = 8 G* sqrt(R* d). Velocity Verlet is
  // unstable beyond 2 (less with damping). A compressed bed (a rigid tool pressing bonded soil) can
  // pass it although the Rayleigh and impact checks passed at the start.
  double contact_omega_dt() const;
  double coordination_number() const;  // mean contacts per particle (walls included)
  size_t wall_contacts() const { return wall_contacts_; }  // planar and mesh walls

  // Checkpoints (checkpoint.cpp): everything the next step reads, so that a run continued from a
  // checkpoint repeats the uninterrupted one bit for bit. load() needs a system built from the
  // same scenario (or a what-if of it): the same effects (history layout) and planar walls; mesh
  // bodies that differ (names, triangle counts) start without contacts. Returns notes on what
  // could not be carried over.
  void save(StateArchive& a, const std::string& key) const;
  std::vector<std::string> load(const StateArchive& a, const std::string& key);
  std::string mesh_signature() const;  // "name triangles" per mesh body

 private:
  void rebuild();
  void sort_by_cell();
  // Each thread owns one contiguous block of slots in every loop of a step (kick and drift, pair
  // forces, walls, the sum of the thread buffers): a particle's data then stays in one core's cache.
  // (Interleaved chunks moved every force and position line between the cores each step: two
  // threads were no faster than one.) Blocks balance pairs + particles; made after each rebuild.
  void make_blocks();
  std::pair<size_t, size_t> block(int tid, size_t n) const;
  // Particles near each planar wall whose plane does not move along its normal, from the positions
  // at the last build (they stay within skin/2 of those until the next rebuild): the wall loop then
  // visits a few hundred particles per wall instead of all. reset_far: clear the contact of a listed
  // particle that is no longer near (a jump of more than skin/2 in one step; after a checkpoint load
  // the build already did it).
  void find_wall_candidates(bool reset_far);
  // E: this thread's energy sums of the step (EnergyBook fields, see kE*).
  // compute_forces(), then (h != 0) the second half kick v += h F / m, w += h T / I of each thread's
  // block in the same parallel region (one fork-join less per step).
  void forces_and_kick(double h);
  struct PairBatch;
  struct RowHits;
  int row_hits(size_t i, uint32_t k0, uint32_t k1, RowHits& h);  // touching pairs among list entries [k0, k1)
  void pair_contact(size_t i, size_t j, double* d, double dist2, double rs, double* hist, PairBatch& b, Vec3* Fi,
                    Vec3* Ti, Vec3* Fj, Vec3* Tj, double* E);
  void flush(PairBatch& b, double* E);  // evaluates the batch's contact law and adds its forces
  struct WallBatch;
  void wall_force(size_t i, size_t w, double dist, Vec3* F, Vec3* T, WallLoad* load, size_t& contacts, double* E,
                  WallBatch& wb);
  void flush(WallBatch& wb, Vec3* F, Vec3* T, WallLoad* load, double* E);  // the waiting wall contacts
  void add_wall_loads(size_t i, size_t w, double li, const Vec3& n, const models::ContactOutput& out, Vec3* F, Vec3* T,
                  WallLoad* load, double* E) const;
  // Bonds [b0, b1), whose i are slots of [own_lo, own_hi): loads into F, T there, a j elsewhere into
  // FS, TS; the indices of those that broke appended to `broke`.
  void bond_forces(size_t b0, size_t b1, size_t own_lo, size_t own_hi, Vec3* F, Vec3* T, Vec3* FS, Vec3* TS,
                   double* E, std::vector<uint32_t>& broke);
  enum { kEDiss = 0, kEStored, kEWork, kEReleased, kEStride = 4 };
  void check_bond_time_step() const;  // throws std::invalid_argument when unsafe and not forced

  SolverSettings s_;
  models::ContactModel model_;
  Particles p_;
  std::vector<PlaneWall> walls_;
  MeshWalls meshes_;
  std::vector<MeshWalls::Acc> mesh_acc_;  // per thread
  double rmax_ = 0;
  NeighborList nl_;
  std::vector<std::vector<uint32_t>> bond_broke_;  // per thread: its bonds that broke this evaluation
  std::vector<uint32_t> broke_all_;                // theirs joined in thread (= bond) order
  mutable BondList bonds_;  // mutable: bonds() const drops the retired bonds (the intact ones stay as they are)
  CellGrid grid_;
  std::vector<int> cell_of_slot_;
  std::vector<uint32_t> cell_start_;
  std::vector<Vec3> x_at_build_;
  std::vector<WallLoad> wall_loads_;
  std::vector<Vec3> wall_n_;     // per step: wall normals
  std::vector<double> wall_d_;   // per step: n . point(t)
  std::vector<std::vector<uint32_t>> wall_near_;  // per wall: candidate slots (find_wall_candidates)
  std::vector<uint8_t> wall_listed_;              // per wall: 1 when wall_near_ is its candidate list
  std::vector<std::vector<Vec3>> tf_, tt_;  // per-thread force/torque buffers (deterministic sums)
  std::vector<size_t> block_;  // nt + 1 slot boundaries (make_blocks)
  std::vector<size_t> reach_;  // per thread: one past the highest slot its block's pairs write
  size_t blocks_for_ = 0;      // particle count block_ was made for; 0: to be made
  std::vector<double> te_;                  // per-thread energy sums, kEStride each
  LoopTuner pair_tuner_;  // the pair loop's way (forces_and_kick)
  EnergyBook energy_;
  int hist_stride_ = 0;
  size_t wall_contacts_ = 0;
  double time_ = 0;
  long steps_ = 0, rebuilds_ = 0, lost_ = 0;
  bool need_rebuild_ = true;
  bool forces_valid_ = false;
  bool has_bonds_ = false;
  size_t n_forced_ = 0;
};

}  // namespace dibble::dem
