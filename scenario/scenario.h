#pragma once
// Scenario files: load (file or built-in text), apply --set overrides, validate every key against the
// schema, and turn the result into a runnable Simulation.
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "contact_law.h"
#include "factories.h"
#include "mesh_body.h"
#include "coupling.h"
#include "registry.h"
#include "planter_driver.h"
#include "planter.h"
#include "sensors.h"
#include "simulation.h"
#include "timestep.h"

namespace dibble::app {

// All problems found, one per line, each naming file:line, the key, the value and what is allowed.
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(const std::vector<std::string>& problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

struct PairSpec {
  std::string a, b;
  std::vector<models::EffectChoice> choices;
  models::ParamValues values;
};

struct WallSpec {
  dem::PlaneWall wall;
  std::string material;
};

struct BodySpec {
  std::string name, material_name;
  int material = -1;
  Vec3 reference = Vec3::Zero();
  dem::MeshMotion motion;
  dem::TriMesh mesh;                // all its meshes, placed, in world coordinates at t = 0
};

struct MechanismSpec {
  mechanism::PlanterSpec planter;
  std::vector<std::string> effects;   // mechanism effects switched on
  dem::TriMesh cup_mesh, jaw_mesh;    // in their hinge frames (the front jaw; the rear is its mirror)
  double end_time = 0, dt = 1e-3, output_interval = 0.005;
};

struct CouplingSpec {
  coupling::CouplingSettings settings;
  std::vector<std::string> observers;  // coupling/observer.h, by name
  int material = -1;  // of cups and jaws
};

struct Scenario {
  std::string source;  // file path, or "builtin:NAME"
  std::string text;    // the effective scenario (after overrides) as TOML, recorded in results
  std::string name;
  dem::RunSettings run;
  std::string output = "results.h5";
  dem::TimeStepPolicy time;
  dem::SolverSettings solver;
  std::vector<models::Material> materials;
  std::vector<PairSpec> pairs;
  std::vector<WallSpec> walls;
  std::vector<BodySpec> bodies;
  std::optional<MechanismSpec> mechanism;
  std::optional<CouplingSpec> coupling;
  std::vector<std::string> notes;   // what was loaded (mesh triangle counts, bounds) and warnings
  std::vector<dem::FactorySpec> factories;  // material index resolved
  std::vector<dem::SensorSpec> sensors;
};

// Parses, applies overrides ("section.key=value"), validates; throws ScenarioError.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});
Scenario load_scenario_text(const std::string& text, const std::string& source,
                            const std::vector<std::string>& overrides = {}, const std::string& base_dir = ".");
// The built-in scenarios (examples/ files embedded by scenario/CMakeLists.txt), by name: "settle",
// "planting", ...; builtin_scenario(name) is their text, nullptr when there is none of that name.
Registry<const char*>& builtin_scenarios();
const char* builtin_scenario(const std::string& name);

// The planter, its driver and the coupling of a coupled run (kept alive by the Simulation).
struct CoupledPlanter {
  std::unique_ptr<mechanism::Planter> planter;
  std::unique_ptr<coupling::PlanterDriver> driver;
  std::unique_ptr<coupling::Coupling> coupling;
};

models::ContactModel build_contact_model(const Scenario& s);
// The time step the scenario asks for, checked (throws std::invalid_argument when unsafe, not forced).
dem::TimeStepReport check_time_step(const Scenario& s, const models::ContactModel& cm);
// Builds the solver, walls, factories and sensors, runs the instant factories, and fixes the time
// step (throws std::invalid_argument with the numbers when unsafe and not forced).
// run_factories = false leaves the instant factories to a checkpoint (Simulation::restore).
std::unique_ptr<dem::Simulation> build_simulation(const Scenario& s, int threads, dem::TimeStepReport* ts = nullptr,
                                                  bool run_factories = true);
// Before continuing from a checkpoint: the keys whose values differ between the checkpoint's
// scenario and this one ("mechanism.lambda: 1.068 -> 1.1"), ignoring [run]. Throws naming the
// checkpoint and the keys when the mechanism or coupling changed although the checkpoint was
// taken after the mechanism started (such a run cannot continue consistently).
std::vector<std::string> checkpoint_changes(const Scenario& s, const std::string& checkpoint);

}  // namespace dibble::app
