#pragma once
// A duration for progress lines ("ETA 2 min 05 s"): rounded to whole seconds first, so that 119.6 s
// reads "2 min 00 s", never "1 min 60 s".
#include <cmath>
#include <cstdio>
#include <string>

namespace dibble {

inline std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  char b[48];
  const double s = std::round(seconds);
  if (s < 60) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 3600) std::snprintf(b, sizeof b, "%.0f min %02.0f s", std::floor(s / 60), std::fmod(s, 60));
  else std::snprintf(b, sizeof b, "%.0f h %02.0f min", std::floor(s / 3600), std::fmod(std::floor(s / 60), 60));
  return b;
}

}  // namespace dibble
