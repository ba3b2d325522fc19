// `dibble._dibble`: the C++ side of `import dibble`. Errors cross as Python exceptions:
// app::ScenarioError -> dibble.ScenarioError (a ValueError with .problems, .file, .line, .column,
// .key of the first problem), std::invalid_argument -> ValueError, other std::exception ->
// RuntimeError (pybind11's own translation).
#include <regex>

#include <pybind11/stl.h>

#include "campaign.h"
#include "h5_writer.h"
#include "py_common.h"
#include "scenario.h"

namespace dibble::py {
namespace {

// "file:line:col: key: ..." (or "file:line: ...", or "--set key=...: ...") -> its parts.
pyb::dict problem_parts(const std::string& p) {
  pyb::dict d;
  d["file"] = pyb::none(), d["line"] = pyb::none(), d["column"] = pyb::none(), d["key"] = pyb::none();
  static const std::regex loc(R"(^(.+?):(\d+)(?::(\d+))?: (.*)$)");
  static const std::regex setk(R"(^--set ([A-Za-z0-9_.\-]+)=)");
  static const std::regex key(R"(^([a-z_]+(?:\.[A-Za-z0-9_\-]+)+)[: =])");
  std::smatch m;
  std::string rest = p;
  if (std::regex_search(p, m, setk)) {
    d["file"] = "--set", d["key"] = m[1].str();
    return d;
  }
  if (std::regex_match(p, m, loc)) {
    d["file"] = m[1].str(), d["line"] = std::stoi(m[2].str());
    if (m[3].matched) d["column"] = std::stoi(m[3].str());
    rest = m[4].str();
  }
  if (std::regex_search(rest, m, key)) d["key"] = m[1].str();
  return d;
}

}  // namespace
}  // namespace dibble::py

PYBIND11_MODULE(_dibble, m) {
  namespace pyb = pybind11;
  using namespace dibble;
  m.doc() = "dibble: DEM soil and rotary duckbill planter simulation (C++ core; see the dibble package)";
  dem::hdf5_process_setup();
  // The loop's campaigns launch the CLI built with this module (DIBBLE_PROGRAM overrides it).
  if (const char* p = std::getenv("DIBBLE_PROGRAM")) calibration::set_program(p);
  else calibration::set_program(DIBBLE_CLI_PATH);
  m.attr("cli_path") = pyb::str(calibration::this_program());

  static pyb::exception<app::ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  scenario_error.doc() = "A scenario or measurement file problem: .problems (all, one per line), and of the first one "
                         ".file, .line, .column and .key (None where it has none).";
  pyb::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const app::ScenarioError& e) {
      pyb::object inst = pyb::reinterpret_borrow<pyb::object>(scenario_error.ptr())(pyb::str(e.what()));
      pyb::list problems;
      for (const auto& s : e.problems()) problems.append(s);
      inst.attr("problems") = problems;
      const pyb::dict parts = py::problem_parts(e.problems().empty() ? std::string(e.what()) : e.problems().front());
      for (auto item : parts) inst.attr(item.first) = item.second;
      PyErr_SetObject(scenario_error.ptr(), inst.ptr());
    }
  });
  py::bind_scenario(m);
  py::bind_run(m);
  py::bind_loop(m);
}
