// The executor file (issue #18): a TOML [executor] table a user keeps per cluster, e.g.
//   [executor]
//   kind = "slurm"
//   partition = "compute"
//   time = "02:00:00"
//   memory = "4G"
//   account = "agri-lab"
//   sbatch_options = ["--qos=short"]
#include <toml++/toml.h>

#include <set>
#include <stdexcept>
#include <string>

#include "campaign.h"

namespace dibble::calibration {

ExecutorSpec read_executor_file(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(path + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  auto where = [&](const toml::node& n) { return path + ":" + std::to_string(n.source().begin.line); };
  const toml::table* t = root["executor"].as_table();
  if (!t) throw std::invalid_argument(path + ": needs an [executor] table (kind = \"slurm\", partition, time, memory, account, sbatch_options)");
  for (const auto& [k, v] : root)
    if (k.str() != "executor") throw std::invalid_argument(where(v) + ": unknown table or key '" + std::string(k.str()) + "' (only [executor])");
  ExecutorSpec ex;
  const std::set<std::string> known = {"kind", "partition", "time", "memory", "account", "sbatch_options", "array_batch", "poll_interval"};
  for (const auto& entry : *t) {
    const toml::node& v = entry.second;  // not a structured binding: clang 14 cannot capture those
    const std::string key(entry.first.str());
    if (!known.count(key))
      throw std::invalid_argument(where(v) + ": unknown key executor." + key +
                                  " (known: kind, partition, time, memory, account, sbatch_options, array_batch, poll_interval)");
    auto text = [&]() {
      if (!v.is_string()) throw std::invalid_argument(where(v) + ": executor." + key + " must be a string");
      return v.value<std::string>().value();
    };
    if (key == "kind") {
      ex.kind = text();
      if (ex.kind != "local" && ex.kind != "slurm")
        throw std::invalid_argument(where(v) + ": executor.kind = \"" + ex.kind + "\" is not one of local, slurm");
    } else if (key == "partition") ex.partition = text();
    else if (key == "time") ex.time_limit = text();
    else if (key == "memory") ex.memory = text();
    else if (key == "account") ex.account = text();
    else if (key == "sbatch_options") {
      const toml::array* a = v.as_array();
      if (!a) throw std::invalid_argument(where(v) + ": executor.sbatch_options must be an array of strings");
      for (const auto& o : *a) {
        if (!o.is_string()) throw std::invalid_argument(where(o) + ": executor.sbatch_options holds a value that is not a string");
        ex.sbatch_options.push_back(o.value<std::string>().value());
      }
    } else if (key == "array_batch") {
      const auto n = v.value<int64_t>();
      if (!v.is_integer() || *n < 1 || *n > 100000) throw std::invalid_argument(where(v) + ": executor.array_batch must be an integer in [1, 100000]");
      ex.array_batch = static_cast<int>(*n);
    } else if (key == "poll_interval") {
      const auto x = v.value<double>();
      if (!x || !(*x >= 0.1 && *x <= 3600)) throw std::invalid_argument(where(v) + ": executor.poll_interval must be a number of seconds in [0.1, 3600]");
      ex.poll_interval = *x;
    }
  }
  return ex;
}

}  // namespace dibble::calibration
