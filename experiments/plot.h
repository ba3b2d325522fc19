#pragma once
// PNG plots from results files: examples/SCRIPT ARG with Debian's /usr/bin/python3 (which sees
// python3-matplotlib and python3-h5py), when both are there; a failed plot says how to rerun it.
#include <iosfwd>
#include <string>

namespace dibble::experiments {

void plot_with(const std::string& script, const std::string& arg, std::ostream& log);

}  // namespace dibble::experiments
