// The loop's verbs (loop/verbs.h) for Python: the same Request, the same run pools and files as
// `dibble compare / diagnose / recalibrate / synthesize / history`; the Python side reads the
// tables they write (dibble/loop.py).
#include <sstream>

#include <pybind11/stl.h>

#include "measurements.h"
#include "py_common.h"
#include "verbs.h"

namespace dibble::py {

void bind_loop(pyb::module_& m) {
  pyb::class_<loop::Request>(m, "_Request")
      .def(pyb::init<>())
      .def_readwrite("measurements", &loop::Request::measurements)
      .def_readwrite("model", &loop::Request::model)
      .def_readwrite("out", &loop::Request::out)
      .def_readwrite("beds", &loop::Request::beds)
      .def_readwrite("ledger", &loop::Request::ledger)
      .def_readwrite("name", &loop::Request::name)
      .def_readwrite("sets", &loop::Request::sets)
      .def_readwrite("ranges", &loop::Request::ranges)
      .def_readwrite("candidates", &loop::Request::candidates)
      .def_readwrite("alpha", &loop::Request::alpha)
      .def_readwrite("max_effects", &loop::Request::max_effects)
      .def_readwrite("fits", &loop::Request::fits)
      .def_readwrite("jobs", &loop::Request::jobs)
      .def_readwrite("threads", &loop::Request::threads)
      .def_readwrite("no_scatter", &loop::Request::no_scatter)
      .def_readwrite("no_check", &loop::Request::no_check)
      .def_readwrite("from_beds", &loop::Request::from_beds);
  // Each returns (exit status, log text); the runs are campaigns of the CLI (GIL released).
  auto verb = [](int (*f)(const loop::Request&, std::ostream&)) {
    return [f](const loop::Request& r) {
      std::ostringstream log;
      int rc;
      {
        pyb::gil_scoped_release nogil;
        rc = f(r, log);
      }
      return std::make_pair(rc, log.str());
    };
  };
  m.def("_compare", verb(&loop::compare));
  m.def("_diagnose", verb(&loop::diagnose));
  m.def("_recalibrate", verb(&loop::recalibrate));
  m.def("_synthesize", [](const loop::Request& r, const std::string& file, uint64_t seed) {
    std::ostringstream log;
    int rc;
    {
      pyb::gil_scoped_release nogil;
      rc = loop::synthesize(r, file, seed, log);
    }
    return std::make_pair(rc, log.str());
  });
  m.def("_history", [](const std::string& ledger) {
    std::ostringstream log;
    const int rc = loop::history(ledger, log);
    return std::make_pair(rc, log.str());
  });
  // A measurement file as data (its problems raise ScenarioError with file and line).
  m.def("_load_measurements", [](const std::string& path) {
    pyb::list out;
    for (const auto& e : loop::load_measurements(path)) {
      pyb::dict d;
      d["name"] = e.name, d["type"] = e.type, d["scenario"] = e.scenario, d["conditions"] = e.conditions;
      pyb::list sc, se;
      for (const auto& s : e.scalars) {
        pyb::dict x;
        x["channel"] = s.channel, x["unit"] = s.unit, x["value"] = s.value, x["uncertainty"] = s.uncertainty;
        sc.append(x);
      }
      for (const auto& s : e.series) {
        pyb::dict x;
        x["channel"] = s.channel, x["unit"] = s.unit, x["t"] = s.t, x["values"] = s.values;
        std::vector<double> sig;
        for (size_t i = 0; i < s.t.size(); ++i) sig.push_back(s.sigma_at(i));
        x["uncertainty"] = sig;
        se.append(x);
      }
      d["scalars"] = sc, d["series"] = se;
      out.append(d);
    }
    return out;
  });
}

}  // namespace dibble::py
