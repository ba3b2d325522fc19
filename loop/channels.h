#pragma once
// What a model run says on an experiment's measured channels: the model's value at every measured
// sample, and the phases of the experiment the errors are broken down by. How a channel is read
// and what the phases are is the experiment type's (experiments/experiment_type.h).
#include <cmath>
#include <string>
#include <vector>

#include "measurements.h"

namespace dibble::loop {

using experiments::Phase;

struct ChannelResult {
  std::string experiment, channel, unit;
  bool series = false;
  std::vector<double> t, measured, sigma, model;  // on the measured samples (a scalar: one, t = 0)
  std::vector<Phase> phases;
  double correlation_time = 0;  // [s] of the measurement's correlated part (measurements.h; 0 = white)
  std::vector<double> repeat = {};  // the correlated part of sigma (the rest is white); empty: none,
                                    // unless correlation_time > 0 (then all of sigma is correlated)
  double repeat_dof = INFINITY;     // degrees of freedom of that correlated part as an estimate
};

// The run's output folder `run_dir` of experiment `e`, read on every measured channel. Throws
// naming the file and what is missing.
std::vector<ChannelResult> read_channels(const Experiment& e, const std::string& run_dir);

// Throws, naming the experiment and channel, when the model cannot be read on one of its channels:
// checked before anything runs.
void check_channels(const Experiment& e, const std::string& file);

}  // namespace dibble::loop
