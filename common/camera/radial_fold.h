// Where a radial distortion stops being monotonic (its "fold"): the edge of a camera model's valid domain.
#pragma once

namespace lightcap::camera_internal {

// Smallest t in (0, t_max] where f(t) <= 0 (or is NaN), for a continuous f with f(0) > 0; t_max when f > 0 at
// every grid point. The sign change is located on `steps` uniform intervals, then refined by bisection to one
// ulp. A dip of f below zero narrower than one interval can be missed, which is why callers pass a fine grid
// (t_max / 512 is 0.35° for a field angle): a lens polynomial that folds over less than that has no meaning.
template <typename F>
double FirstNonPositive(const F& f, double t_max, int steps) {
  double lo = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const double t = t_max * static_cast<double>(i) / static_cast<double>(steps);
    if (f(t) > 0.0) {
      lo = t;
      continue;
    }
    double hi = t;  // invariant: f(lo) > 0, f(hi) <= 0
    while (true) {
      const double mid = lo + 0.5 * (hi - lo);
      if (mid <= lo || mid >= hi) break;
      if (f(mid) > 0.0) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return hi;
  }
  return t_max;
}

}  // namespace lightcap::camera_internal
