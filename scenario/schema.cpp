#include "schema.h"
#include "registry.h"

#include <algorithm>
#include <sstream>

#include "effect.h"
#include "effects.h"
#include "mesh_shapes.h"
#include "sensors.h"

namespace dibble::app {

const char* type_name(KeyType t) {
  switch (t) {
    case KeyType::Float: return "float";
    case KeyType::Int: return "integer";
    case KeyType::Bool: return "boolean";
    case KeyType::String: return "string";
    case KeyType::Vec3: return "array of 3 floats";
    case KeyType::Vec2: return "array of 2 floats";
    case KeyType::StringList: return "array of strings";
    case KeyType::Rows: return "array of arrays of floats";
  }
  return "?";
}

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
using K = KeyType;

// "file" (a CAD file, read by the scenario layer) and every registered procedural mesh type.
std::vector<std::string> mesh_types() {
  std::vector<std::string> t{"file"};
  for (const auto& n : dem::shapes::shape_kinds().names()) t.push_back(n);
  return t;
}
std::string mesh_type_doc() {
  std::string d = "file: a CAD file";
  for (const auto& n : dem::shapes::shape_kinds().names()) d += "; " + n + ": " + dem::shapes::shape_kinds().at(n).doc;
  return d;
}

// "name: what it records; ..." of every registered sensor kind.
std::string sensor_type_doc() {
  std::string d;
  for (const auto& name : dem::sensor_kinds().names()) d += (d.empty() ? "" : "; ") + name + ": " + dem::sensor_kinds().at(name).doc;
  return d;
}

std::vector<SectionSpec> make_schema() {
  std::vector<SectionSpec> s;
  s.push_back({"run", false, "What to simulate for how long, and where results go.",
               {{"name", K::String, "-", "\"run\"", -inf, inf, "name of the run, recorded in the results"},
                {"end_time", K::Float, "s", "1.0", 0, 1e6, "simulated time at which the run ends"},
                {"frame_interval", K::Float, "s", "0.1", 0, 1e6,
                 "particle frames written every ... (first and last frame always; 0 = only those)"},
                {"progress_interval", K::Float, "s (wall clock)", "2.0", 0, 3600,
                 "seconds between progress lines (0 = silent)"},
                {"output", K::String, "-", "\"results.h5\"", -inf, inf,
                 "results file name inside the output directory (an .xdmf file is written beside it)"},
                {"checkpoint_at", K::Float, "s", "0.0", 0, 1e6,
                 "write a checkpoint (the whole state: `dibble run --from FILE` continues from it, bit for bit) "
                 "at this time, as OUT/checkpoint_<t>.h5 (0 = none); e.g. the settled soil before a what-if study"},
                {"checkpoint_interval", K::Float, "s", "0.0", 0, 1e6,
                 "also write a checkpoint every ... of simulated time (0 = none)"},
                {"stop_kinetic_energy", K::Float, "J", "0.0", 0, 1e6,
                 "end the run early once the kinetic energy per particle is below this (checked every 200 steps; "
                 "0 = never): a heap at rest"},
                {"stop_not_before", K::Float, "s", "0.0", 0, 1e6, "... but not before this time"},
                {"checkpoint_end", K::Bool, "-", "true", -inf, inf,
                 "write OUT/checkpoint.h5 at the end of the run, also when it is interrupted (Ctrl-C)"}}});
  s.push_back({"time", false, "The time step and its safety checks.",
               {{"dt", K::Float, "s", "0.0", 0, 1, "time step; 0 = rayleigh_fraction x the Rayleigh time, or min_steps_per_contact steps of the Hertz contact where that is shorter"},
                {"rayleigh_fraction", K::Float, "-", "0.28", 0.01, 1,
                 "fraction of the Rayleigh time used when dt = 0 (the seed uses 28 %)"},
                {"max_rayleigh_fraction", K::Float, "-", "0.4", 0.01, 1,
                 "largest accepted dt as a fraction of the Rayleigh time"},
                {"impact_speed", K::Float, "m/s", "1.0", 1e-6, 1e3,
                 "largest expected impact speed, for the Hertz contact-duration check"},
                {"min_steps_per_contact", K::Float, "-", "5.0", 1, 1e4,
                 "smallest accepted number of steps in a Hertz contact at impact_speed"},
                {"max_bond_omega_dt", K::Float, "-", "1.5", 0.01, 2.0,
                 "bonded particles: largest accepted omega_max dt, omega_max a Gershgorin bound of the highest "
                 "frequency of a particle held by its bonds (velocity Verlet is unstable beyond 2); checked "
                 "when bonds form. Also the level above which `dibble run` warns about the contact network "
                 "(Hertz and Mindlin springs, checked every 500 steps; a second warning above 2)"},
                {"force", K::Bool, "-", "false", -inf, inf, "run even when the time step is unsafe"},
                {"settle_dt", K::Float, "s", "0.0", 0, 1,
                 "a larger time step for the filling and settling before settle_until (checked against the "
                 "Rayleigh time and the contact duration as dt is; dt takes over at settle_until); 0 = dt "
                 "throughout. The settled bed is another packing, and not always of the same statistics: on the "
                 "seed-scale bin, twice dt kept the bed height and the bonds formed within the packing scatter "
                 "but raised the coordination number by 1 %; 28 % of the Rayleigh time gave a 2 % denser bed "
                 "(docs/benchmarks.md, \"A larger step for settling\"; bench/settle_step.sh measures a case)"},
                {"settle_until", K::Float, "s", "0.0", 0, 1e6,
                 "when settle_dt ends: at most coupling.start_time (the planter runs at dt) and at least one "
                 "settle_dt before any bond_time (bonds form and are checked at dt)"}}});
  s.push_back({"domain", false, "The simulated region. Particles that leave it are removed (and counted).",
               {{"min", K::Vec3, "m", "", -inf, inf, "lower corner", {}, true},
                {"max", K::Vec3, "m", "", -inf, inf, "upper corner", {}, true},
                {"skin", K::Float, "m", "0.0", 0, 1, "Verlet skin of the neighbour list; 0 = half the smallest radius"},
                {"gravity", K::Vec3, "m/s^2", "[0.0, 0.0, -9.81]", -inf, inf, "gravitational acceleration"}}});
  s.push_back({"library", false, "Material and pair data kept in another file.",
               {{"materials", K::String, "-", "\"\"", -inf, inf,
                 "a TOML file of [[materials]] and [[pairs]] (path relative to the scenario), or "
                 "\"builtin:seed\" for the seed paper's soil and steel (models/data/seed_materials.toml); "
                 "entries in the scenario replace same-named ones"}}});
  s.push_back({"materials", true, "Bulk materials. Give shear_modulus (EDEM's convention) or youngs_modulus.",
               {{"name", K::String, "-", "", -inf, inf, "material name", {}, true},
                {"density", K::Float, "kg/m^3", "", 1, 1e5, "solid density", {}, true},
                {"shear_modulus", K::Float, "Pa", "", 1e2, 1e13, "shear modulus G"},
                {"youngs_modulus", K::Float, "Pa", "", 1e2, 1e13, "Young's modulus E (G = E / (2 (1 + nu)))"},
                {"poisson", K::Float, "-", "", 0, 0.4999, "Poisson's ratio", {}, true}}});
  s.push_back({"pairs", true,
               "The contact law of a material pair: one effect per role, chosen by name, and the effects' "
               "parameters (see the effect tables below and `dibble models`).",
               {{"materials", K::StringList, "-", "", -inf, inf, "the two material names", {}, true},
                {"normal", K::String, "-", "\"hertz\"", -inf, inf, "normal-force effect, or \"none\""},
                {"tangential", K::String, "-", "\"mindlin\"", -inf, inf, "tangential-force effect, or \"none\""},
                {"rolling", K::String, "-", "\"none\"", -inf, inf, "rolling-resistance effect, or \"none\""},
                {"bond", K::String, "-", "\"none\"", -inf, inf,
                 "bond effect (\"parallel\": EDEM Hertz-Mindlin with bonding), or \"none\""},
                {"extras", K::StringList, "-", "[]", -inf, inf, "further effects (cohesion, adhesion...), in order"}}});
  s.push_back({"walls", true, "Planar walls. An infinite wall is one-sided (particles stay on the side the normal points to); a finite wall is a thin two-sided plate.",
               {{"name", K::String, "-", "\"wall\"", -inf, inf, "wall name (wall loads are reported by name)"},
                {"type", K::String, "-", "\"plane\"", -inf, inf, "wall kind", {"plane"}},
                {"point", K::Vec3, "m", "", -inf, inf, "a point of the plane (the centre of a finite wall)", {}, true},
                {"normal", K::Vec3, "-", "", -inf, inf, "normal towards the particles (normalised)", {}, true},
                {"material", K::String, "-", "", -inf, inf, "material name", {}, true},
                {"velocity", K::Vec3, "m/s", "[0.0, 0.0, 0.0]", -inf, inf, "translation velocity"},
                {"axis_u", K::Vec3, "-", "[1.0, 0.0, 0.0]", -inf, inf, "first in-plane axis of a finite wall"},
                {"half_size", K::Vec2, "m", "[0.0, 0.0]", 0, inf,
                 "half sizes of a finite wall along axis_u and normal x axis_u; [0, 0] = infinite"}}});
  s.push_back({"bodies", true,
               "Rigid bodies made of triangle meshes ([[meshes]] name their body). Torque is reported about the "
               "reference point. Motion: fixed; constant (the reference point moves at `velocity` and the body "
               "turns at `omega` about it); table (rows [t, x, y, z] or [t, x, y, z, rx, ry, rz]: reference-point "
               "position and rotation vector (axis x angle, rad) relative to the mesh as placed, interpolated "
               "linearly in position and by slerp in orientation, first/last pose held outside the table); "
               "external (driven through the API, e.g. by the mechanism coupling).",
               {{"name", K::String, "-", "", -inf, inf, "body name (loads and output are reported by name)", {}, true},
                {"material", K::String, "-", "", -inf, inf, "material name", {}, true},
                {"reference_point", K::Vec3, "m", "[0.0, 0.0, 0.0]", -inf, inf,
                 "reference point at t = 0: torques are about it, and a constant-motion body turns about it"},
                {"motion", K::String, "-", "\"fixed\"", -inf, inf, "how the body moves (servo: a force-controlled press)",
                 {"fixed", "constant", "table", "external", "servo"}},
                {"servo_axis", K::Vec3, "-", "[0.0, 0.0, -1.0]", -inf, inf, "servo: the direction it presses in"},
                {"servo_force", K::Float, "N", "0.0", 0, 1e9, "servo: target force of the particles against it"},
                {"servo_gain", K::Float, "m/s/N", "1e-4", 0, 1e3, "servo: speed per newton of force error"},
                {"servo_max_speed", K::Float, "m/s", "0.05", 0, 1e3, "servo: speed limit"},
                {"servo_start", K::Float, "s", "0.0", 0, 1e6, "servo: it stays where placed before this time"},
                {"velocity", K::Vec3, "m/s", "[0.0, 0.0, 0.0]", -inf, inf, "constant motion: reference-point velocity"},
                {"omega", K::Vec3, "rad/s", "[0.0, 0.0, 0.0]", -inf, inf, "constant motion: angular velocity (world frame)"},
                {"table", K::Rows, "s, m, rad", "[]", -inf, inf, "table motion: rows of time and pose (increasing times)"}}});
  SectionSpec me{"meshes", true,
                 "Triangle meshes: CAD files (STL, OBJ, PLY, glTF... through assimp) or procedural shapes. Placed by "
                 "x -> R(rotate_axis, rotate_angle) (scale x) + translate. Thin shells are two-sided.",
                 {{"name", K::String, "-", "\"mesh\"", -inf, inf, "mesh name (for messages)"},
                  {"body", K::String, "-", "", -inf, inf, "the [[bodies]] entry this mesh belongs to", {}, true},
                  {"type", K::String, "-", "", -inf, inf,
                   mesh_type_doc(), mesh_types(), true},
                  {"file", K::String, "-", "\"\"", -inf, inf, "mesh file (path relative to the scenario)"},
                  {"scale", K::Float, "-", "1.0", 1e-9, 1e9, "unit scale of the file (0.001 for a file in mm)"},
                  {"size", K::Vec3, "m", "[0.1, 0.1, 0.1]", 0, 1e3, "box: edge lengths; plate: the first two"},
                  {"edge", K::Float, "m", "0.005", 1e-6, 1e3, "largest triangle edge of plates and boxes (pressure-map resolution)"},
                  {"open_top", K::Bool, "-", "false", -inf, inf, "box: leave out the top face (z = +size/2)"},
                  {"open_bottom", K::Bool, "-", "false", -inf, inf, "box: leave out the bottom face (with open_top: a tube)"},
                  {"radius", K::Float, "m", "0.05", 1e-6, 1e3, "cylinder radius; funnel radius at z = 0"},
                  {"radius_top", K::Float, "m", "0.05", 0, 1e3, "funnel radius at z = height"},
                  {"height", K::Float, "m", "0.1", 1e-6, 1e3, "cylinder or funnel height"},
                  {"segments", K::Int, "-", "48", 3, 1e5, "triangles around a cylinder or funnel"},
                  {"bottom", K::Bool, "-", "true", -inf, inf, "cylinder: closed at z = 0"},
                  {"top", K::Bool, "-", "false", -inf, inf, "cylinder: closed at z = height"},
                  {"side", K::String, "-", "\"front\"", -inf, inf, "jaw: front (x >= 0) or rear (x <= 0)", {"front", "rear"}},
                  {"length", K::Float, "m", "0.1", 1e-4, 10, "jaw: hinge line to tip"},
                  {"depth", K::Float, "m", "0.06", 1e-4, 10, "jaw pair: beak depth along x at the top"},
                  {"width", K::Float, "m", "0.05", 1e-4, 10, "jaw: beak width along y at the top"},
                  {"tip_width", K::Float, "m", "0.01", 0, 10, "jaw: width of the tip edge"},
                  {"divisions", K::Int, "-", "6", 1, 1000, "jaw: subdivisions of each face"},
                  {"rotate_axis", K::Vec3, "-", "[0.0, 0.0, 1.0]", -inf, inf, "placement rotation axis"},
                  {"rotate_angle", K::Float, "deg", "0.0", -3600, 3600, "placement rotation angle"},
                  {"translate", K::Vec3, "m", "[0.0, 0.0, 0.0]", -inf, inf, "placement translation"}}};
  me.by_type = {{"file", {"file", "scale"}}};
  for (const auto& name : dem::shapes::shape_kinds().names()) me.by_type[name] = dem::shapes::shape_kinds().at(name).keys;
  s.push_back(me);
  s.push_back({"mechanism", false,
               "The rotary duckbill planter (mechanism/planter.h): a frame at forward speed v, a disc turning at "
               "omega with Z hanging cups at radius R, each with two cam-driven jaws. Give two (or more, consistent) "
               "of radius, omega, speed and lambda = R omega / v. Cups and jaws are steel shells of the procedural "
               "prism duckbill (or CAD meshes in their hinge frames) with density-derived mass and inertia. "
               "`dibble mechanism FILE` runs it alone.",
               {{"radius", K::Float, "m", "0.0", 0, 10, "R: radius of the cup hinges (0 = derive from the others)"},
                {"omega", K::Float, "rad/s", "0.0", 0, 1e4, "disc speed (0 = derive); the seed: 1.57"},
                {"speed", K::Float, "m/s", "0.0", 0, 100, "forward speed v (0 = derive)"},
                {"lambda", K::Float, "-", "0.0", 0, 100, "kinematic ratio R omega / v (0 = derive); the seed: 1.068"},
                {"cups", K::Int, "-", "3", 1, 24, "Z: duckbill planters on the disc"},
                {"axle_height", K::Float, "m", "0.5", -10, 10, "height of the spindle axis at t = 0"},
                {"start_x", K::Float, "m", "0.0", -1e3, 1e3, "frame position along x at t = 0"},
                {"phase", K::Float, "deg", "0.0", -360, 360, "disc angle at t = 0 (0: cup 0 at its lowest point)"},
                {"cup_length", K::Float, "m", "0.12", 1e-3, 10, "cup hinge to jaw hinges"},
                {"jaw_length", K::Float, "m", "0.1", 1e-3, 10, "jaw hinges to the closed tip"},
                {"jaw_depth", K::Float, "m", "0.06", 1e-3, 10, "D: beak depth along x; jaw hinges at x = +-D/2"},
                {"jaw_width", K::Float, "m", "0.05", 1e-3, 10, "beak width along y"},
                {"tip_width", K::Float, "m", "0.01", 0, 10, "width of the closed tip edge"},
                {"shell_thickness", K::Float, "m", "0.002", 1e-5, 0.1, "wall thickness of cups and jaws (shells)"},
                {"density", K::Float, "kg/m^3", "7850.0", 1, 1e5, "density of cups and jaws (20 steel: 7850)"},
                {"cup_mesh", K::String, "-", "\"\"", -inf, inf,
                 "CAD mesh of a cup in its hinge frame (hinge at the origin, axis y, hanging along -z); \"\" = "
                 "procedural; a closed mesh is a solid, an open one a shell"},
                {"jaw_mesh", K::String, "-", "\"\"", -inf, inf,
                 "CAD mesh of the front jaw in its hinge frame (hinge line through the origin along y, the jaw at "
                 "x <= 0 below it); the rear jaw is its mirror image; \"\" = procedural"},
                {"mesh_scale", K::Float, "-", "1.0", 1e-9, 1e9, "unit scale of cup_mesh and jaw_mesh (0.001: mm)"},
                {"frame_mass", K::Float, "kg", "10.0", 1e-6, 1e6, "mass of the frame (its inertia does not act)"},
                {"disc_mass", K::Float, "kg", "4.0", 1e-6, 1e6, "mass of the disc (a uniform disc of radius R)"},
                {"cam", K::Rows, "deg", "[[-5.0, 0.0], [20.0, 25.0], [50.0, 25.0], [80.0, 0.0]]", -360, 360,
                 "cam table: rows [cup phase from the lowest point, jaw opening]; 3-4-5 polynomial rises between rows"},
                {"jaws", K::String, "-", "\"prescribed\"", -inf, inf,
                 "prescribed: the jaws follow the cam exactly; compliant: the cam only opens them, a preloaded "
                 "spring closes them (soil can push them open)", {"prescribed", "compliant"}},
                {"spring_stiffness", K::Float, "N m/rad", "2.0", 0, 1e6, "compliant jaws: closing spring stiffness"},
                {"spring_preload", K::Float, "N m", "0.5", 0, 1e6, "compliant jaws: closing torque at angle 0"},
                {"effects", K::StringList, "-", "[]", -inf, inf,
                 "mechanism effects switched on: spindle_friction (Coulomb torque in the spindle bearing), "
                 "jaw_hinge_friction (Coulomb torque in every jaw hinge)", [] {
                   std::vector<std::string> names;
                   for (const auto& e : mechanism::mechanism_effects()) names.push_back(e.name);
                   return names;
                 }()},
                {"spindle_friction", K::Float, "N m", "0.0", 0, 1e5, "effect spindle_friction: bearing torque"},
                {"hinge_friction", K::Float, "N m", "0.0", 0, 1e5, "effect jaw_hinge_friction: torque per hinge"},
                {"end_time", K::Float, "s", "0.0", 0, 1e5, "dibble mechanism: run until (0 = one disc revolution)"},
                {"dt", K::Float, "s", "0.001", 1e-7, 1, "dibble mechanism: time step"},
                {"output_interval", K::Float, "s", "0.005", 0, 100, "dibble mechanism: rows written every ..."}}});
  s.push_back({"coupling", false,
               "Mechanism-DEM co-simulation (coupling/coupling.h): the [mechanism]'s cups and jaws become mesh bodies "
               "of the soil; each coupling interval the mechanism steps once and the DEM sub-cycles `substeps` steps "
               "with interpolated poses; the soil loads (averaged over the interval) act on the mechanism in the next "
               "interval. Before start_time the planter stands still at its initial pose (idle_planter).",
               {{"substeps", K::Int, "-", "10", 1, 100000, "DEM steps per mechanism step (the coupling interval / dt)"},
                {"start_time", K::Float, "s", "0.0", 0, 1e6, "DEM time at which the planter starts moving"},
                {"instantaneous", K::Bool, "-", "false", -inf, inf,
                 "pass the last DEM step's loads instead of the interval average"},
                {"material", K::String, "-", "\"steel\"", -inf, inf, "material of the cups and jaws"},
                {"record_interval", K::Float, "s", "0.005", 0, 100, "mechanism rows (/series/mechanism) every ..."},
                {"idle_planter", K::String, "-", "\"absent\"", -inf, inf,
                 "before start_time: absent: the cups and jaws take no contacts, the soil fills and settles as if the "
                 "planter were not there (particles overlapping them at the start are counted and reported); present: "
                 "they stand in the soil bin and carry what lands on them", {"absent", "present"}},
                {"observers", K::StringList, "-", "[\"planting\"]", -inf, inf,
                 "what the experiments watch in the run (coupling/observer.h); planting: the free surface before "
                 "planting, the tip's entry and exit events, the soil's speed near the tip at every event, the hole"}}});
  SectionSpec f{"factories", true, "Particle sources, run in order.",
                {{"name", K::String, "-", "\"factory\"", -inf, inf, "factory name"},
                 {"type", K::String, "-", "", -inf, inf, "lattice: simple-cubic lattice; fill: random, no overlaps; "
                  "pour: random at a mass rate over [start, end]", {"lattice", "fill", "pour"}, true},
                 {"material", K::String, "-", "", -inf, inf, "material name", {}, true},
                 {"region_min", K::Vec3, "m", "", -inf, inf, "lower corner of the region", {}, true},
                 {"region_max", K::Vec3, "m", "", -inf, inf, "upper corner of the region", {}, true},
                 {"radius", K::Float, "m", "0.0", 0, 10, "radius of every particle (0: use radius_min/radius_max)"},
                 {"radius_min", K::Float, "m", "0.0", 0, 10, "radii uniform in [radius_min, radius_max]"},
                 {"radius_max", K::Float, "m", "0.0", 0, 10, "radii uniform in [radius_min, radius_max]"},
                 {"velocity", K::Vec3, "m/s", "[0.0, 0.0, 0.0]", -inf, inf, "initial velocity"},
                 {"spacing", K::Float, "m", "0.0", 0, 10, "lattice spacing (0 = one diameter)"},
                 {"count", K::Int, "-", "0", 0, 1e9, "fill: number of particles (0 = use packing_fraction)"},
                 {"packing_fraction", K::Float, "-", "0.3", 0, 0.6, "fill: target solid fraction of the region"},
                 {"mass_rate", K::Float, "kg/s", "", 0, 1e6, "pour: generated mass per second", {}, false},
                 {"start", K::Float, "s", "0.0", 0, 1e6, "pour: start time"},
                 {"end", K::Float, "s", "1.0", 0, 1e6, "pour: end time"},
                 {"interval", K::Float, "s", "0.01", 1e-6, 1e3, "pour: time between insertions"},
                 {"seed", K::Int, "-", "1", 0, 9e15, "random seed (same seed, same packing; a lattice: the same radii)"},
                 {"psd", K::String, "-", "\"none\"", -inf, inf,
                  "particle size distribution by DIAMETER (instead of radius/radius_min/radius_max): discrete: "
                  "psd_sizes rows [diameter, fraction]; uniform: in [psd_min, psd_max]; normal: psd_mean, psd_sd, "
                  "truncated to [psd_min, psd_max]; lognormal: psd_median (d50), psd_sigma (of ln d), truncated; sieve: "
                  "psd_sizes rows [sieve size, cumulative mass fraction passing] (always by mass). The inserted "
                  "fractions are reported against the target at the end of the fill (log, summary, /series/psd_NAME)",
                  {"none", "discrete", "uniform", "normal", "lognormal", "sieve"}},
                 {"psd_basis", K::String, "-", "\"mass\"", -inf, inf,
                  "what the psd's fractions count: mass (a sieve analysis) or number", {"mass", "number"}},
                 {"psd_sizes", K::Rows, "m, -", "[]", 0, 10,
                  "discrete: rows [diameter, fraction] (normalised); sieve: rows [sieve size, fraction passing 0..1]"},
                 {"psd_mean", K::Float, "m", "0.0", 0, 10, "normal: mean diameter"},
                 {"psd_sd", K::Float, "m", "0.0", 0, 10, "normal: standard deviation of the diameter"},
                 {"psd_median", K::Float, "m", "0.0", 0, 10, "lognormal: median diameter d50"},
                 {"psd_sigma", K::Float, "-", "0.0", 0, 10, "lognormal: standard deviation of ln d"},
                 {"psd_min", K::Float, "m", "0.0", 0, 10, "uniform, normal, lognormal: smallest diameter (truncation)"},
                 {"psd_max", K::Float, "m", "0.0", 0, 10, "uniform, normal, lognormal: largest diameter (truncation)"}}};
  f.by_type = {{"lattice", {"spacing", "seed"}}, {"fill", {"count", "packing_fraction", "seed"}},
               {"pour", {"mass_rate", "start", "end", "interval", "seed"}}};
  s.push_back(f);
  SectionSpec se{"sensors", true, "Sampled time series, written to /series/NAME in the results file.",
                 {{"name", K::String, "-", "", -inf, inf, "sensor name", {}, true},
                  {"type", K::String, "-", "", -inf, inf,
                   sensor_type_doc(),
                   dem::sensor_types(), true},
                  {"interval", K::Float, "s", "0.01", 1e-7, 1e6, "sampling interval"},
                  {"point", K::Vec3, "m", "[0.0, 0.0, 0.0]", -inf, inf, "a point of the plane"},
                  {"normal", K::Vec3, "-", "[0.0, 0.0, 1.0]", -inf, inf, "plane normal / flux direction"},
                  {"axis_u", K::Vec3, "-", "[1.0, 0.0, 0.0]", -inf, inf, "in-plane axis of a finite plane"},
                  {"half_size", K::Vec2, "m", "[0.0, 0.0]", 0, inf, "half sizes of a finite plane; [0, 0] = infinite"},
                  {"region_min", K::Vec3, "m", "[0.0, 0.0, 0.0]", -inf, inf, "lower corner of the box"},
                  {"region_max", K::Vec3, "m", "[0.0, 0.0, 0.0]", -inf, inf, "upper corner of the box"},
                  {"wall", K::String, "-", "\"\"", -inf, inf, "name of the wall whose load is recorded"},
                  {"body", K::String, "-", "\"\"", -inf, inf, "name of the mesh body whose load is recorded"}}};
  for (const auto& name : dem::sensor_kinds().names()) se.by_type[name] = dem::sensor_kinds().at(name).keys;
  s.push_back(se);
  return s;
}
}  // namespace

const std::vector<SectionSpec>& schema() {
  static const std::vector<SectionSpec> s = make_schema();
  return s;
}

const SectionSpec* find_section(const std::string& name) {
  for (const auto& s : schema())
    if (s.name == name) return &s;
  return nullptr;
}

const KeySpec* find_key(const SectionSpec& s, const std::string& key) {
  for (const auto& k : s.keys)
    if (k.name == key) return &k;
  return nullptr;
}

std::string nearest(const std::string& w, const std::vector<std::string>& options) { return nearest_name(w, options); }

static std::string range_text(double lo, double hi) {
  std::ostringstream os;
  if (lo == -inf && hi == inf) return "";
  os << "[" << (lo == -inf ? std::string("-inf") : (std::ostringstream() << lo).str()) << ", "
     << (hi == inf ? std::string("inf") : (std::ostringstream() << hi).str()) << "]";
  return os.str();
}

std::string schema_markdown() {
  std::ostringstream os;
  os << "# Scenario files\n\n"
     << "<!-- Generated by `dibble docs` from scenario/schema.cpp, the sensor and effect registries; a test checks it is current. -->\n\n"
     << "A scenario is a TOML file in SI units. `dibble check FILE` validates it without running; `dibble run FILE` "
        "runs it. Every key is checked before anything runs: an unknown key is reported with its file, line and the "
        "nearest valid key; a wrong type or an out-of-range value with the key, the value and the allowed range. "
        "`--set section.key=value` (for arrays of tables `section.N.key` with N counted from 0, or "
        "`section.NAME.key` where NAME is the entry's `name`, or for pairs `pairs.soil-steel.key`) overrides a "
        "value and goes through the same checks.\n\n";
  for (const auto& s : schema()) {
    os << "## " << (s.array ? "[[" + s.name + "]]" : "[" + s.name + "]") << "\n\n" << s.doc << "\n\n";
    os << "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
    for (const auto& k : s.keys) {
      std::string doc = k.doc;
      if (!k.choices.empty()) {
        doc += " (one of:";
        for (const auto& c : k.choices) doc += " `" + c + "`";
        doc += ")";
      }
      for (const auto& [type, keys] : s.by_type)
        if (std::find(keys.begin(), keys.end(), k.name) != keys.end()) doc += " [type " + type + "]";
      os << "| `" << k.name << "` | " << type_name(k.type) << " | " << k.unit << " | "
         << (k.required ? "required" : (k.def.empty() ? "-" : "`" + k.def + "`")) << " | "
         << range_text(k.min, k.max) << " | " << doc << " |\n";
    }
    os << "\n";
  }
  // What each sensor writes: the columns of /series/NAME, which measurement files read by name.
  os << "## Sensor columns\n\nEach sensor writes `/series/NAME/data` (time first) with these columns; a declared experiment "
        "type reads them by name (docs/experiments.md).\n\n| sensor type | columns |\n|---|---|\n";
  for (const auto& name : dem::sensor_kinds().names()) {
    dem::SensorSpec spec;
    spec.type = name;
    std::string cols;
    for (auto c : dem::make_sensor(spec)->columns()) {
      for (size_t p = 0; (p = c.find('|', p)) != std::string::npos; p += 2) c.replace(p, 1, "\\|");  // markdown cell
      cols += (cols.empty() ? "`" : ", `") + c + "`";
    }
    os << "| `" << name << "` | " << cols << " |\n";
  }
  os << "\n";
  os << "## Effects and their pair parameters\n\n"
     << "A `[[pairs]]` table takes the parameters of the effects it selects. Parameters with the same name are "
        "shared by the effects of a pair (e.g. `restitution` sets both the Hertz and the Mindlin damping).\n\n";
  for (const auto* e : models::Registry::instance().all()) {
    os << "### " << models::role_name(e->role) << " = \"" << e->name << "\"\n\n"
       << e->summary << ". Source: " << e->source << "."
       << (e->role == models::Role::Bond ? " Acts on bonded pairs, gap or overlap alike. State per bond: " +
                                               std::to_string(e->history_slots) + " doubles."
                                         : " History slots per contact: " + std::to_string(e->history_slots) + ".")
       << "\n\n";
    if (e->params.empty()) {
      os << "No parameters.\n\n";
      continue;
    }
    os << "| key | unit | default | range | meaning |\n|---|---|---|---|---|\n";
    for (const auto& p : e->params)
      os << "| `" << p.name << "` | " << p.unit << " | `" << p.def << "` | " << range_text(p.min, p.max) << " | "
         << p.doc << " |\n";
    os << "\n";
  }
  return os.str();
}

}  // namespace dibble::app
