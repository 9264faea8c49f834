#pragma once
// Overlap history of one collision: the two zero crossings of the overlap by linear
// interpolation between steps (as tests/dem/reference/extract.py does for LIGGGHTS) and
// the largest overlap. Used by the contact tests and by `softsand verify`.
#include <algorithm>

namespace softsand::dem {

struct CollisionRecorder {
  double prev_t = 0, prev_d = 0;
  bool started = false;
  double t_in = -1, t_out = -1, max_d = 0;  // s, s, m
  void record(double t, double d) {
    if (started) {
      if (prev_d <= 0 && d > 0 && t_in < 0) t_in = prev_t + (0 - prev_d) / (d - prev_d) * (t - prev_t);
      if (prev_d > 0 && d <= 0 && t_in >= 0 && t_out < 0) t_out = prev_t + (0 - prev_d) / (d - prev_d) * (t - prev_t);
    }
    started = true;
    prev_t = t;
    prev_d = d;
    max_d = std::max(max_d, d);
  }
  double contact_time() const { return t_out - t_in; }
};

}  // namespace softsand::dem
