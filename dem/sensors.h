#pragma once
// Sensors: sampled time series of mass flow, velocity statistics, kinetic energy, coordination
// number, bed height, bond statistics and wall loads. Each sensor produces one row of named values per sample.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "registry.h"
#include "system.h"

namespace dibble::dem {

struct SensorSpec {
  std::string name;
  std::string type;   // mass_flow_plane, mass_flow_box, velocity_region, kinetic_energy, coordination, bed
  double interval = 0.01;  // sampling interval [s]
  Vec3 point = Vec3::Zero(), normal = Vec3::UnitZ();  // plane sensors
  Vec3 axis_u = Vec3::UnitX();
  double half_u = 0, half_v = 0;   // plane: finite extent (0 = infinite)
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // box and region sensors
  std::string wall;   // wall_load: the wall's name; body_load: the mesh body's name
};

class Sensor {
 public:
  explicit Sensor(SensorSpec s) : s_(std::move(s)) {}
  virtual ~Sensor() = default;
  const SensorSpec& spec() const { return s_; }
  virtual std::vector<std::string> columns() const = 0;  // "name [unit]"
  virtual void after_step(const System&) {}               // every step (flux counting)
  virtual std::vector<double> sample(const System&) = 0;  // one row, at the sample times
  bool due(double t) const { return t + 1e-12 >= next_; }
  // Checkpoints: the next sample time plus what a sensor accumulates between samples.
  void save(StateArchive& a, const std::string& key) const;  // checkpoint.cpp
  void load(const StateArchive& a, const std::string& key);
  void advance() { next_ += s_.interval; }
  void start_at(double t) { next_ = t; }

 protected:
  virtual void save_extra(StateArchive&, const std::string&) const {}
  virtual void load_extra(const StateArchive&, const std::string&) {}
  SensorSpec s_;
  double next_ = 0;
};

// The kinds of sensor, each registered beside its class in sensors.cpp: adding one is a class and
// its registrar; the scenario schema, its docs and validation take the name, doc and keys from here.
struct SensorKind {
  std::string doc;                // what it records (one line)
  std::vector<std::string> keys;  // the [[sensors]] keys it reads besides name, type and interval
  std::function<std::unique_ptr<Sensor>(const SensorSpec&)> make;
};
Registry<SensorKind>& sensor_kinds();
struct SensorRegistrar {
  SensorRegistrar(const std::string& name, SensorKind k) { sensor_kinds().add(name, std::move(k)); }
};

// Throws UnknownName (the known types, the nearest) for a type that is not registered.
std::unique_ptr<Sensor> make_sensor(const SensorSpec& s);
std::vector<std::string> sensor_types();  // sorted

}  // namespace dibble::dem
