// dibble.Run: build a scenario's simulation and run it, whole or in pieces (run(until=t)), with a
// progress callback that can stop it; particle arrays as NumPy views (no copies); mesh bodies'
// poses and loads; External bodies driven from Python; checkpoints. The run is the CLI's
// (`dibble run`): the same results.h5, metrics.csv, summary.txt and checkpoints.
#include <filesystem>
#include <memory>
#include <sstream>

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "atomic_file.h"
#include "h5_reader.h"
#include "planting_metrics.h"
#include "py_common.h"
#include "py_scenario.h"

namespace dibble::py {
namespace {

using Vec3 = dibble::Vec3;

// External bodies set from Python: between two sets the pose moves on with the velocities given
// (so that the contacts see a pose consistent with the body's velocity within the interval).
struct PythonBodyDriver final : dem::StepHook {
  struct State {
    size_t body;
    Vec3 x, v, w;
    dem::Quat q;
    double t;
  };
  std::vector<State> states;
  // The pose for the coming step: the step moves the particles to t + dt and evaluates the forces
  // there, as prescribed bodies move_to(t + dt) (dem/system.cpp).
  void before_step(dem::System& sys) override {
    for (const State& s : states) {
      const double dt = sys.time() + sys.settings().dt - s.t;
      const Vec3 rot = s.w * dt;
      const double a = rot.norm();
      const dem::Quat dq = a > 0 ? dem::Quat(Eigen::AngleAxisd(a, rot / a)) : dem::Quat::Identity();
      sys.mesh_bodies()[s.body].set_state(s.x + s.v * dt, (dq * s.q).normalized(), s.v, s.w);
    }
  }
};

struct PyRun {
  PyScenario scenario;
  int threads = 1;
  std::string out;  // results folder ("" = none)
  std::unique_ptr<dem::Simulation> sim;
  std::unique_ptr<dem::H5Writer> writer;
  std::ostringstream log;
  size_t log_read = 0;
  PythonBodyDriver driver;
  bool driver_added = false;
  dem::RunResult result;
  std::vector<std::string> notes;

  ~PyRun() {
    try {
      if (sim && sim->started() && !sim->finished()) finish();
    } catch (...) {
    }
  }

  void start_if_needed() {
    if (sim->started()) return;
    if (writer) log << "results: " << writer->path() << "\n";
    sim->start(writer.get(), log);
  }

  std::string take_log() {
    const std::string s = log.str();
    std::string fresh = s.substr(std::min(log_read, s.size()));
    log_read = s.size();
    return fresh;
  }

  pyb::dict finish() {
    if (!sim->started()) start_if_needed();
    result = sim->finish();
    std::string summary = result.summary;
    if (writer && scenario.sc.coupling && dem::H5Reader(writer->path()).has("series/mechanism")) {
      const auto m = experiments::planting_metrics(writer->path());
      write_file_atomically(out + "/metrics.csv", experiments::metrics_csv(m));
      summary += "planting results (" + out + "/metrics.csv):\n" + experiments::metrics_text(m);
    }
    if (!out.empty()) write_file_atomically(out + "/summary.txt", summary);
    result.summary = summary;
    writer.reset();
    return state();
  }

  pyb::dict state() const {
    pyb::dict d;
    d["time"] = sim->system().time();
    d["end_time"] = sim->end_time();
    d["particles"] = sim->system().particles().size();
    d["started"] = sim->started();
    d["finished"] = sim->finished();
    if (sim->finished()) {
      d["steps"] = result.steps;
      d["wall_time"] = result.wall_time;
      d["interrupted"] = result.interrupted;
      d["at_rest"] = result.at_rest;
      d["summary"] = result.summary;
    }
    return d;
  }

  size_t body_index(const std::string& name) const {
    const auto& b = sim->system().mesh_bodies();
    std::string names;
    for (size_t k = 0; k < b.size(); ++k) {
      if (b[k].name() == name) return k;
      names += (names.empty() ? "" : ", ") + b[k].name();
    }
    throw pyb::key_error("no mesh body '" + name + "' (bodies: " + (names.empty() ? "none" : names) + ")");
  }
};

std::unique_ptr<PyRun> make_run(const PyScenario& s, int threads, const std::optional<std::string>& out,
                                const std::optional<std::string>& from) {
  auto r = std::make_unique<PyRun>();
  r->scenario = s, r->threads = threads, r->out = out.value_or("");
  const app::Scenario& sc = r->scenario.sc;
  dem::TimeStepReport ts;
  if (from) r->notes = app::checkpoint_changes(sc, *from);  // refuses inconsistent continuations
  r->sim = app::build_simulation(sc, threads, &ts, !from);
  dem::RunSettings run = sc.run;
  run.progress_interval = 0;  // progress goes to the callback; the log keeps warnings and notes
  if (!r->out.empty()) {
    std::filesystem::create_directories(r->out);
    run.checkpoint_dir = r->out;
  } else {
    run.checkpoint_dir.clear();
  }
  r->sim->set_run_settings(run);
  if (from) {
    for (const auto& n : r->sim->restore(*from)) r->notes.push_back(n);
    if (r->sim->system().time() >= sc.run.end_time - 1e-12)
      throw std::invalid_argument("checkpoint " + *from + " is at t = " + std::to_string(r->sim->system().time()) +
                                  " s, not before run.end_time = " + std::to_string(sc.run.end_time) + " s: nothing to run");
  }
  r->log << "time step: " << ts.message << "\n";
  if (!r->out.empty())
    r->writer = std::make_unique<dem::H5Writer>(r->out + "/" + sc.output, sc.text, r->sim->system().model().describe(), threads);
  return r;
}

// A (rows x cols) NumPy view of `data` owned by `base` (no copy).
template <class T>
pyb::array view(T* data, std::vector<ssize_t> shape, const pyb::object& base) {
  std::vector<ssize_t> strides(shape.size(), sizeof(T));
  for (int k = int(shape.size()) - 2; k >= 0; --k) strides[k] = strides[k + 1] * shape[k + 1];
  return pyb::array(pyb::dtype::of<T>(), shape, strides, data, base);
}

Vec3 vec3(const std::vector<double>& v, const char* what) {
  if (v.size() != 3) throw pyb::value_error(std::string(what) + " needs 3 values, got " + std::to_string(v.size()));
  return Vec3(v[0], v[1], v[2]);
}

}  // namespace

void bind_run(pyb::module_& m) {
  pyb::class_<PyRun>(m, "_Run")
      .def(pyb::init(&make_run), pyb::arg("scenario"), pyb::arg("threads") = 1, pyb::arg("out") = pyb::none(),
           pyb::arg("from_checkpoint") = pyb::none())
      .def("advance",
           [](PyRun& r, double until, const std::function<bool(pyb::dict)>& cb, long every) {
             r.start_if_needed();
             bool py_error = false;
             // Called with the GIL released around the stepping; the callback takes it back, and also
             // lets Ctrl-C (KeyboardInterrupt) stop the run between steps.
             dem::ProgressCallback call = [&](const dem::Progress& p) {
               pyb::gil_scoped_acquire gil;
               if (PyErr_CheckSignals() != 0) {
                 py_error = true;
                 return false;
               }
               if (!cb) return true;
               pyb::dict d;
               d["step"] = p.step, d["total"] = p.total, d["time"] = p.time, d["particles"] = p.particles;
               d["steps_per_second"] = p.steps_per_second, d["eta_seconds"] = p.eta_seconds;
               try {
                 return cb(d);
               } catch (pyb::error_already_set& e) {
                 e.restore();
                 py_error = true;
                 return false;
               }
             };
             bool more;
             {
               pyb::gil_scoped_release nogil;
               more = r.sim->advance(until, call, cb ? std::max(1L, every) : 200);
             }
             if (py_error) throw pyb::error_already_set();
             return more;
           },
           pyb::arg("until"), pyb::arg("callback") = pyb::none(), pyb::arg("every") = 100)
      .def("finish", &PyRun::finish)
      .def("state", &PyRun::state)
      .def("take_log", &PyRun::take_log)
      .def_readonly("notes", &PyRun::notes)
      .def_property_readonly("time", [](const PyRun& r) { return r.sim->system().time(); })
      .def_property_readonly("dt", [](const PyRun& r) { return r.sim->system().settings().dt; })
      .def_property_readonly("end_time", [](const PyRun& r) { return r.sim->end_time(); })
      .def_property_readonly("results_path",
                             [](const PyRun& r) -> pyb::object {
                               if (r.out.empty()) return pyb::none();
                               return pyb::str(r.out + "/" + r.scenario.sc.output);
                             })
      .def_property_readonly("model", [](const PyRun& r) { return r.sim->system().model().describe(); })
      .def("particle_arrays",
           [](pyb::object self) {
             PyRun& r = self.cast<PyRun&>();
             dem::Particles& p = r.sim->system().particles();
             const ssize_t n = ssize_t(p.size());
             pyb::dict d;
             auto v3 = [&](std::vector<Vec3>& v) { return view(v.data()->data(), {n, 3}, self); };
             d["position"] = v3(p.x), d["velocity"] = v3(p.v), d["angular_velocity"] = v3(p.w);
             d["force"] = v3(p.f), d["torque"] = v3(p.t), d["external_force"] = v3(p.f_ext);
             d["radius"] = view(p.r.data(), {n}, self), d["mass"] = view(p.m.data(), {n}, self);
             d["id"] = view(p.id.data(), {n}, self), d["material"] = view(p.mat.data(), {n}, self);
             return d;
           })
      .def("particles_moved", [](PyRun& r) { r.sim->system().invalidate(); })
      .def("bodies",
           [](const PyRun& r) {
             std::vector<std::string> v;
             for (const auto& b : r.sim->system().mesh_bodies()) v.push_back(b.name());
             return v;
           })
      .def("body",
           [](const PyRun& r, const std::string& name) {
             const dem::MeshBody& b = r.sim->system().mesh_bodies()[r.body_index(name)];
             auto l = [](const Vec3& v) { return std::vector<double>{v.x(), v.y(), v.z()}; };
             pyb::dict d;
             d["name"] = b.name();
             d["position"] = l(b.position());
             d["orientation"] = std::vector<double>{b.orientation().w(), b.orientation().x(), b.orientation().y(), b.orientation().z()};
             d["velocity"] = l(b.velocity()), d["angular_velocity"] = l(b.angular_velocity());
             d["force"] = l(b.load.force), d["torque"] = l(b.load.torque);
             d["triangles"] = b.triangles();
             d["external"] = b.motion().kind == dem::MeshMotion::Kind::External;
             return d;
           })
      .def("set_body_state",
           [](PyRun& r, const std::string& name, const std::vector<double>& x, const std::vector<double>& q,
              const std::vector<double>& v, const std::vector<double>& w) {
             const size_t k = r.body_index(name);
             dem::System& sys = r.sim->system();
             if (sys.mesh_bodies()[k].motion().kind != dem::MeshMotion::Kind::External)
               throw pyb::value_error("mesh body '" + name + "' is not driven from outside: give it motion = \"external\" in "
                                      "its [[bodies]] entry to set its pose from Python");
             if (q.size() != 4) throw pyb::value_error("orientation needs 4 values (w, x, y, z)");
             PythonBodyDriver::State s{k, vec3(x, "position"), vec3(v, "velocity"), vec3(w, "angular_velocity"),
                                       dem::Quat(q[0], q[1], q[2], q[3]).normalized(), sys.time()};
             bool found = false;
             for (auto& o : r.driver.states)
               if (o.body == k) o = s, found = true;
             if (!found) r.driver.states.push_back(s);
             if (!r.driver_added) r.sim->add_hook(&r.driver), r.driver_added = true;
             sys.mesh_bodies()[k].set_state(s.x, s.q, s.v, s.w);
           },
           pyb::arg("name"), pyb::arg("position"), pyb::arg("orientation") = std::vector<double>{1, 0, 0, 0},
           pyb::arg("velocity") = std::vector<double>{0, 0, 0}, pyb::arg("angular_velocity") = std::vector<double>{0, 0, 0})
      .def("save_checkpoint", [](const PyRun& r, const std::string& path) { r.sim->save(path); });
}

}  // namespace dibble::py
