#pragma once
// The model ledger (issue #8): every model version that was compared with a measurement file,
// with its effects and values, the data it was fitted to, and its error per channel and phase.
// A folder: models.csv (one row per version) and errors.csv (one row per version, experiment,
// channel and phase). Rows are appended with a flush; a version compared again replaces its rows.
#include <string>
#include <vector>

#include "runs.h"

namespace dibble::loop {

void ledger_add(const std::string& dir, const ModelVersion& m, const std::string& measurements, const std::vector<MisfitRow>& rows,
                double chi2, size_t samples, const std::string& model_description);

// The versions in order with their total chi2 per sample and each channel's NRMSE: a table.
std::string history_text(const std::string& dir);

}  // namespace dibble::loop
