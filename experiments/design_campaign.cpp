// `dibble calibrate run`: the cases of a design as a campaign of virtual tests.
#include "design_campaign.h"
#include "atomic_file.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <stdexcept>

#include "campaign.h"
#include "csv.h"
#include "run_reader.h"

namespace dibble::experiments {
namespace {

// A table as HDF5 (h5py: f["table"][()], f["table"].attrs["columns"]), beside its CSV.
void write_table_h5(const std::string& path, const std::vector<std::string>& columns, const std::vector<double>& data,
                    const std::string& source) {
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error("cannot write " + path);
  hsize_t dims[2] = {columns.empty() ? 0 : data.size() / columns.size(), columns.size()};
  hid_t sp = H5Screate_simple(2, dims, nullptr);
  hid_t ds = H5Dcreate2(f, "table", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (!data.empty()) H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  auto attr = [&](const char* name, const std::string& text) {
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, std::max<size_t>(1, text.size()));
    hid_t s1 = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(ds, name, t, s1, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, t, text.empty() ? "" : text.c_str());
    H5Aclose(a), H5Sclose(s1), H5Tclose(t);
  };
  std::string cols;
  for (size_t c = 0; c < columns.size(); ++c) cols += (c ? ";" : "") + columns[c];
  attr("columns", cols);
  attr("design", source);
  H5Dclose(ds), H5Sclose(sp), H5Fclose(f);
}

}  // namespace

// Runs every case of a design CSV (calibrate design) as a campaign of `dibble calibrate repose`
// processes (resumable, --jobs at a time), then gathers each case's mean angle over its replicates
// into OUT/responses.csv, ready for `calibrate fit`.
int run_design_campaign(const std::string& design_csv, const std::string& test, const VirtualTestOptions& t, int jobs,
                        std::ostream& log, const calibration::ExecutorSpec& executor) {
  std::ifstream in(design_csv);
  if (!in) throw std::invalid_argument("calibrate run: cannot read the design " + design_csv);
  std::vector<std::string> keys, head;
  std::vector<calibration::CampaignCase> cases;
  std::vector<std::vector<std::string>> values;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto cells = split_csv(line);
    if (head.empty()) {
      head = cells;
      for (const auto& h : head)
        if (h != "run" && h != "point" && h.rfind("coded ", 0) != 0) keys.push_back(h);
      if (keys.empty()) throw std::invalid_argument(design_csv + ": no factor columns (expected a calibrate design CSV)");
      continue;
    }
    calibration::CampaignCase c;
    char id[16];
    std::snprintf(id, sizeof id, "%03zu", cases.size() + 1);
    c.id = id;
    std::vector<std::string> v;
    for (size_t k = 0; k < head.size() && k < cells.size(); ++k)
      if (std::find(keys.begin(), keys.end(), head[k]) != keys.end()) c.overrides.push_back(head[k] + "=" + cells[k]), v.push_back(cells[k]);
    cases.push_back(c), values.push_back(v);
  }
  calibration::CampaignSpec spec;
  spec.dir = t.out;
  spec.program = calibration::this_program();
  const bool shear = test == "shear";
  spec.command = {"calibrate", shear ? "shear" : "repose"};
  if (!shear) spec.command.insert(spec.command.end(), {"--replicates", std::to_string(t.replicates)});
  for (const auto& p : t.params) spec.command.insert(spec.command.end(), {"--param", p});
  for (const auto& s : t.overrides) spec.command.insert(spec.command.end(), {"--set", s});
  spec.cases = cases;
  spec.jobs = jobs, spec.threads = t.threads;
  spec.executor = executor;
  const auto res = calibration::run_campaign(spec, log);
  const std::vector<std::string> rnames =
      shear ? std::vector<std::string>{"cohesion_kPa", "phi_deg", "coulomb_r2"}
            : std::vector<std::string>{"repose_angle_deg", "replicates", "spread_between_replicates_deg"};
  std::vector<std::string> columns{"run"};
  columns.insert(columns.end(), keys.begin(), keys.end());
  columns.insert(columns.end(), rnames.begin(), rnames.end());
  AtomicFileStream out(t.out + "/responses.csv");
  for (size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << columns[c];
  out << "\n";
  std::vector<double> table;  // rows x columns, for responses.h5
  size_t done = 0;
  for (size_t c = 0; c < res.size(); ++c) {
    if (res[c].state != calibration::CaseResult::State::Done && res[c].state != calibration::CaseResult::State::AlreadyDone) continue;
    std::vector<double> resp;
    try {
      if (shear) {
        const std::string f = res[c].dir + "/coulomb.csv";
        resp = {csv_column(f, "cohesion", false) / 1e3, csv_column(f, "phi", false),
                csv_column(f, "r2", false)};
      } else {
        const std::vector<double> a = repose_angles(res[c].dir);
        double m = 0, s2 = 0;
        for (double x : a) m += x / a.size();
        for (double x : a) s2 += (x - m) * (x - m);
        resp = {m, double(a.size()), a.size() > 1 ? std::sqrt(s2 / (a.size() - 1)) : 0.0};
      }
    } catch (const std::exception& err) {
      log << "case " << cases[c].id << ": " << err.what() << "\n";
      continue;
    }
    if (resp.size() != rnames.size()) continue;
    out << cases[c].id;
    table.push_back(std::stod(cases[c].id));
    for (const auto& v : values[c]) out << "," << v, table.push_back(std::stod(v));
    for (double v : resp) out << "," << v, table.push_back(v);
    out << "\n";
    ++done;
  }
  out.commit();
  write_table_h5(t.out + "/responses.h5", columns, table, design_csv);
  log << done << "/" << res.size() << " cases -> " << t.out << "/responses.csv and responses.h5 (fit it with: "
            << "dibble calibrate fit " << t.out << "/responses.csv --response " << rnames[0] << " --factor KEY=LOW:HIGH ...)\n";
  return done == res.size() ? 0 : 1;
}

}  // namespace dibble::experiments
