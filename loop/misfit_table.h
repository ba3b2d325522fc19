#pragma once
// The errors of a model on the measurements: per channel (phase "all") and per phase of every
// series channel (calibration/misfit.h: RMSE, NRMSE, bias, chi2, peak error, lag), as tables.
#include <string>
#include <vector>

#include "channels.h"
#include "misfit.h"

namespace dibble::loop {

using Response = std::vector<ChannelResult>;  // every experiment's every channel, in file order

struct MisfitRow {
  std::string experiment, channel, phase, unit;
  calibration::Misfit m;
};
std::vector<MisfitRow> misfit_table(const Response& r);
double total_chi2(const Response& r, size_t* samples = nullptr);
std::string misfit_csv(const std::vector<MisfitRow>& rows);
std::string misfit_text(const std::vector<MisfitRow>& rows);
// measured, model and sigma per sample, for the overlay plots (OUT/overlay.csv)
std::string overlay_csv(const Response& r);
// The phase of sample i of channel c ("all" outside every phase).
std::string phase_of(const ChannelResult& c, size_t i);

}  // namespace dibble::loop
