#include "misfit_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace dibble::loop {

std::string phase_of(const ChannelResult& c, size_t i) {
  std::string phase = "all";
  for (const auto& p : c.phases)
    if (c.t[i] >= p.from && c.t[i] < p.to) phase = p.name;
  return phase;
}

std::vector<MisfitRow> misfit_table(const Response& r) {
  std::vector<MisfitRow> rows;
  for (const auto& c : r) {
    rows.push_back({c.experiment, c.channel, "all", c.unit, calibration::misfit(c.t, c.measured, c.model, c.sigma)});
    if (!c.series || c.phases.size() < 2) continue;
    for (const auto& p : c.phases) {
      ChannelResult s;
      for (size_t i = 0; i < c.t.size(); ++i)
        if (c.t[i] >= p.from && c.t[i] < p.to)
          s.t.push_back(c.t[i]), s.measured.push_back(c.measured[i]), s.model.push_back(c.model[i]), s.sigma.push_back(c.sigma[i]);
      if (s.t.empty()) continue;
      rows.push_back({c.experiment, c.channel, p.name, c.unit, calibration::misfit(s.t, s.measured, s.model, s.sigma)});
    }
  }
  return rows;
}

double total_chi2(const Response& r, size_t* samples) {
  double chi2 = 0;
  size_t n = 0;
  for (const auto& c : r) {
    const auto m = calibration::misfit(c.t, c.measured, c.model, c.sigma);
    chi2 += m.chi2, n += m.n;
  }
  if (samples) *samples = n;
  return chi2;
}

std::string misfit_csv(const std::vector<MisfitRow>& rows) {
  std::ostringstream os;
  os.precision(6);
  os << "experiment,channel,phase,unit,samples,rmse,nrmse,bias,chi2,chi2_per_sample,peak_error,lag [s]\n";
  for (const auto& r : rows)
    os << r.experiment << "," << r.channel << "," << r.phase << "," << r.unit << "," << r.m.n << "," << r.m.rmse << "," << r.m.nrmse
       << "," << r.m.bias << "," << r.m.chi2 << "," << (r.m.n ? r.m.chi2 / r.m.n : NAN) << "," << r.m.peak_error << "," << r.m.lag << "\n";
  return os.str();
}

std::string misfit_text(const std::vector<MisfitRow>& rows) {
  // Columns as wide as their longest name (at least the header's), so that long experiment names
  // ("direct-shear-100kPa") keep the numbers under their headers.
  int we = 18, wc = 14;
  for (const auto& r : rows) {
    we = std::max(we, static_cast<int>(r.experiment.size()));
    wc = std::max(wc, static_cast<int>(r.channel.size()));
  }
  std::ostringstream os;
  char b[600];
  std::snprintf(b, sizeof b, "%-*s %-*s %-28s %5s %11s %7s %11s %9s %11s %8s\n", we, "experiment", wc, "channel", "phase", "n",
                "RMSE", "NRMSE", "bias", "chi2/n", "peak err", "lag [s]");
  os << b;
  for (const auto& r : rows) {
    std::snprintf(b, sizeof b, "%-*s %-*s %-28s %5zu %11.4g %7.3f %11.4g %9.3g %11.4g %8.4f  [%s]\n", we, r.experiment.c_str(), wc,
                  r.channel.c_str(), r.phase == "all" ? "all" : ("  " + r.phase).c_str(), r.m.n, r.m.rmse, r.m.nrmse, r.m.bias,
                  r.m.n ? r.m.chi2 / r.m.n : NAN, r.m.peak_error, r.m.lag, r.unit.c_str());
    os << b;
  }
  return os.str();
}

std::string overlay_csv(const Response& r) {
  std::ostringstream os;
  os.precision(8);
  os << "experiment,channel,unit,phase,t [s],measured,model,sigma\n";
  for (const auto& c : r)
    for (size_t i = 0; i < c.t.size(); ++i) {
      const std::string phase = phase_of(c, i);
      os << c.experiment << "," << c.channel << "," << c.unit << "," << phase << "," << c.t[i] << "," << c.measured[i] << ","
         << c.model[i] << "," << c.sigma[i] << "\n";
    }
  return os.str();
}

}  // namespace dibble::loop
