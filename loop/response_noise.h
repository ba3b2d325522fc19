#pragma once
// The correlated-noise model (noise_model.h) of a response's measured samples, as every fit of
// the loop uses it: per channel the stated uncertainty with the measurement's correlation time
// (measurement files: `uncertainty`, one or per sample, and `correlation_time`), plus the model's
// packing scatter (runs.h: model_scatter) with the correlation time of a replicate packing's
// difference from the model's own run.
#include "noise_model.h"
#include "runs.h"

namespace dibble::loop {

// stated: the response with the stated uncertainty only (before add_scatter); scatter may be
// empty (no scatter estimated), rep may be empty (no replicate: white model noise).
NoiseModel response_noise(const Response& stated, const Scatter& scatter, const Response& rep);

}  // namespace dibble::loop
