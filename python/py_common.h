#pragma once
// Shared by the binding files: the module's parts and the ScenarioError translation.
#include <pybind11/pybind11.h>

namespace dibble::py {
namespace pyb = pybind11;

void bind_scenario(pyb::module_& m);
void bind_run(pyb::module_& m);
void bind_loop(pyb::module_& m);

}  // namespace dibble::py
