#pragma once
// Picks the faster of two ways of running a loop that give the same results bit for bit, by
// timing them on the run itself. Which is faster depends on the machine and the case, not only on
// its size: the pair loop's branch per listed pair is a coin toss in a dense random bed, but the
// branch predictor learns the whole pattern of a lattice bed or of a small shear box (it changes
// little from step to step), and then the branch is cheaper than finding the touching pairs first.
// Every `period` calls the other way runs `window` calls, then the way in use `window` calls; the
// cheaper of the two (time per unit of work, e.g. per listed pair; the other only when 2 % cheaper)
// is kept. A choice never changes
// a result, so a busy machine can only make it pick the slower way, never a different answer.
#include <cstdint>

namespace dibble::dem {

class LoopTuner {
 public:
  explicit LoopTuner(int initial = 0, long period = 1024, long window = 16)
      : way_(initial), period_(period), window_(window) {}
  // Always `way` from now on (0 or 1; tests and benchmarks), or timed again (-1).
  void fix(int way) { fixed_ = way; }
  // The way to run the next call (0 or 1).
  int next() const {
    if (fixed_ >= 0) return fixed_;
    const long phase = calls_ % period_;
    return phase < window_ ? 1 - way_ : way_;
  }
  // The time the call that next() chose took, per unit of its work.
  void record(int way, double seconds_per_unit) {
    if (fixed_ >= 0) return;
    const long phase = calls_ % period_;
    if (phase < 2 * window_) sum_[way] += seconds_per_unit, n_[way] += 1;
    if (phase == 2 * window_ - 1) {  // both ways measured: keep the cheaper
      // (A 2 % margin: a way is left only for one clearly faster, not for noise.)
      if (n_[0] > 0 && n_[1] > 0 && sum_[1 - way_] / n_[1 - way_] < 0.98 * (sum_[way_] / n_[way_])) way_ = 1 - way_;
      sum_[0] = sum_[1] = 0;
      n_[0] = n_[1] = 0;
    }
    ++calls_;
  }
  int way() const { return way_; }

 private:
  int way_;
  int fixed_ = -1;
  long period_, window_;
  long calls_ = 0;
  double sum_[2] = {0, 0};
  long n_[2] = {0, 0};
};

}  // namespace dibble::dem
