// Ceres reports through glog: a rank-deficient covariance or a failed evaluation is logged as an error even where
// the caller expects it and reports it itself (calibration's covariance message, a light's problems). GlogQuiet
// raises glog's threshold to FATAL for its lifetime.
#pragma once

#include <glog/logging.h>

namespace lightcap::solve {

class GlogQuiet {
 public:
  GlogQuiet() : saved_(FLAGS_minloglevel) { FLAGS_minloglevel = google::GLOG_FATAL; }
  ~GlogQuiet() { FLAGS_minloglevel = saved_; }
  GlogQuiet(const GlogQuiet&) = delete;
  GlogQuiet& operator=(const GlogQuiet&) = delete;

 private:
  int saved_;
};

}  // namespace lightcap::solve
