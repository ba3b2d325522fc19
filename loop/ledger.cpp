#include "ledger.h"

#include "csv.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace dibble::loop {
namespace fs = std::filesystem;
namespace {

std::vector<std::string> read_lines(const std::string& path) {
  std::vector<std::string> v;
  std::ifstream f(path);
  for (std::string l; std::getline(f, l);) v.push_back(l);
  return v;
}

// A ledger row's cells; an error names the file and line when it is not one of ours.
std::vector<std::string> cells(const std::string& line, const std::string& path, size_t k, size_t need) {
  auto c = split_csv(line);
  if (c.size() < need)
    throw std::runtime_error(path + ":" + std::to_string(k + 1) + ": " + std::to_string(c.size()) + " cells, a ledger row has " +
                             std::to_string(need) + " (is this a dibble ledger?)");
  return c;
}

std::string quote(std::string s) {  // one CSV cell: no quotes or line breaks inside
  while (!s.empty() && s.back() == '\n') s.pop_back();
  for (auto& c : s)
    if (c == '"') c = '\'';
    else if (c == '\n') c = '|';
  return "\"" + s + "\"";
}

// Rewrites `path` without the rows of `name` (column 1), then appends `rows`; written aside and renamed.
void replace_rows(const std::string& path, const std::string& header, const std::string& name, const std::vector<std::string>& rows) {
  auto lines = read_lines(path);
  std::ostringstream os;
  os << header << "\n";
  for (size_t k = 1; k < lines.size(); ++k)
    if (!lines[k].empty() && cells(lines[k], path, k, 2).at(1) != name) os << lines[k] << "\n";
  for (const auto& r : rows) os << r << "\n";
  std::ofstream(path + ".partial") << os.str();
  fs::rename(path + ".partial", path);
}

int version_of(const std::string& dir, const std::string& name) {
  const std::string path = dir + "/models.csv";
  const auto lines = read_lines(path);
  int last = 0;
  for (size_t k = 1; k < lines.size(); ++k) {
    if (lines[k].empty()) continue;
    const auto c = cells(lines[k], path, k, 2);
    const int v = static_cast<int>(parse_number(c[0], path + ":" + std::to_string(k + 1) + ": version"));
    if (c[1] == name) return v;
    last = std::max(last, v);
  }
  return last + 1;
}

}  // namespace

void ledger_add(const std::string& dir, const ModelVersion& m, const std::string& measurements, const std::vector<MisfitRow>& rows,
                double chi2, size_t samples, const std::string& description) {
  fs::create_directories(dir);
  const int v = version_of(dir, m.name);
  std::string sets;
  for (const auto& s : m.sets) sets += (sets.empty() ? "" : " ; ") + s;
  std::ostringstream mr;
  mr.precision(6);
  mr << v << "," << m.name << "," << m.parent << "," << quote(m.fitted_to) << "," << quote(measurements) << "," << chi2 << "," << samples
     << "," << chi2 / std::max<size_t>(samples, 1) << "," << quote(sets) << "," << quote(m.note) << "," << quote(description);
  replace_rows(dir + "/models.csv", "version,model,parent,fitted_to,compared_with,chi2,samples,chi2_per_sample,sets,note,effects",
               m.name, {mr.str()});
  std::vector<std::string> er;
  for (const auto& r : rows) {
    std::ostringstream os;
    os.precision(6);
    os << v << "," << m.name << "," << r.experiment << "," << r.channel << "," << r.phase << "," << r.unit << "," << r.m.n << ","
       << r.m.rmse << "," << r.m.nrmse << "," << r.m.bias << "," << r.m.chi2 << "," << r.m.peak_error << "," << r.m.lag;
    er.push_back(os.str());
  }
  replace_rows(dir + "/errors.csv", "version,model,experiment,channel,phase,unit,samples,rmse,nrmse,bias,chi2,peak_error,lag", m.name, er);
}

std::string history_text(const std::string& dir) {
  const auto models = read_lines(dir + "/models.csv"), errors = read_lines(dir + "/errors.csv");
  if (models.size() < 2) throw std::runtime_error(dir + ": no model versions in " + dir + "/models.csv (run dibble compare --ledger " + dir + ")");
  std::vector<std::string> channels;
  std::map<std::pair<std::string, std::string>, double> nrmse;  // (model, experiment/channel) -> NRMSE
  for (size_t k = 1; k < errors.size(); ++k) {
    if (errors[k].empty()) continue;
    const auto c = cells(errors[k], dir + "/errors.csv", k, 13);
    if (c[4] != "all") continue;
    const std::string ch = c[2] + "/" + c[3];
    if (std::find(channels.begin(), channels.end(), ch) == channels.end()) channels.push_back(ch);
    nrmse[{c[1], ch}] = parse_number(c[8], dir + "/errors.csv:" + std::to_string(k + 1) + ": nrmse");
  }
  std::ostringstream os;
  char b[200];
  std::snprintf(b, sizeof b, "%-3s %-22s %-18s %12s", "v", "model", "parent", "chi2/sample");
  os << b;
  for (const auto& ch : channels) os << "  " << ch << " NRMSE";
  os << "\n";
  bool undefined = false;
  for (size_t k = 1; k < models.size(); ++k) {
    if (models[k].empty()) continue;
    const auto c = cells(models[k], dir + "/models.csv", k, 11);
    std::snprintf(b, sizeof b, "%-3s %-22s %-18s %12.4g", c[0].c_str(), c[1].c_str(), c[2].c_str(),
                  parse_number(c[7], dir + "/models.csv:" + std::to_string(k + 1) + ": chi2_per_sample"));
    os << b;
    for (const auto& ch : channels) {
      auto it = nrmse.find({c[1], ch});
      const int w = static_cast<int>(ch.size() + 6);
      if (it == nrmse.end() || !std::isfinite(it->second)) {
        std::snprintf(b, sizeof b, "  %*s", w, "-");
        undefined = true;
      } else {
        std::snprintf(b, sizeof b, "  %*.4f", w, it->second);
      }
      os << b;
    }
    os << "\n";
  }
  // NRMSE is the RMSE over the measured values' span (|value| for a single one): none for a
  // measured 0 (the seed's "the flow changes slightly", 0 +- 0.005 kg/s), nor for a channel the
  // version was not compared on; chi2/sample still counts those samples.
  if (undefined) os << "(-: no NRMSE: the channel not compared for that version, or its measured values span nothing, a single 0)\n";
  return os.str();
}

}  // namespace dibble::loop
