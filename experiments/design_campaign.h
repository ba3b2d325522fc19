#pragma once
// The cases of a design CSV (dibble calibrate design) run as a campaign of virtual tests: one
// `dibble calibrate repose` (or shear) process per case, resumable, `jobs` at a time, with the test
// options `t` (its parameters, scenario overrides, replicates, threads; t.out is the campaign
// folder); each case's responses gathered by column name into OUT/responses.csv and .h5, ready for
// `dibble calibrate fit`:
//   repose: repose_angle_deg (the mean over replicates), replicates, spread_between_replicates_deg
//   shear:  cohesion_kPa, phi_deg, coulomb_r2
// Exit code 0 when every case gave its responses.
#include <iosfwd>
#include <string>

#include "campaign.h"
#include "virtual_tests.h"

namespace dibble::experiments {

int run_design_campaign(const std::string& design_csv, const std::string& test, const VirtualTestOptions& t, int jobs,
                        std::ostream& log, const calibration::ExecutorSpec& executor = {});

}  // namespace dibble::experiments
