#include "plot.h"

#include <cstdlib>
#include <filesystem>
#include <ostream>

namespace dibble::experiments {

void plot_with(const std::string& script, const std::string& arg, std::ostream& log) {
  const std::string path = std::string(DIBBLE_SOURCE_DIR) + "/examples/" + script;
  if (!std::filesystem::exists(path) || !std::filesystem::exists("/usr/bin/python3")) return;
  const std::string cmd = "/usr/bin/python3 " + path + " " + arg;
  log.flush();
  if (std::system(cmd.c_str()) != 0) log << "(plot failed; run: " << cmd << ")\n";
}

}  // namespace dibble::experiments
