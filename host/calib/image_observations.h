// Pattern observations from image files: detection over a list of images of one camera (lightcap intrinsics).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/pattern/pattern_detector.h"
#include "common/studio/studio.h"
#include "host/calib/calibration_data.h"

namespace lightcap::calib {

// What happened to one image.
struct ImageDetectionRecord {
  std::filesystem::path path;
  bool found = false;
  PatternDetectionMethod method = PatternDetectionMethod::kNone;
  std::string message;  // why not found
};

struct ImageObservationOptions {
  PatternDetectorOptions detector;
  // Standard deviation of a detected point per coordinate (pixels) for the whitening. A guess for real detections
  // (the bundle adjustment's variance factor reports the actual level and scales the covariance); 0.5 px is
  // above what OpenCV's detectors reach on sharp 8-bit images, so real outliers still stand out at 5σ.
  double sigma_px = 0.5;
};

// Detects `pattern` in every image (one camera, one view per image) and returns the calibration input: one camera
// `camera_id` of `model` with the images' size, object points of the pattern, one view per image (named by file
// name) and one observation per image where the pattern was found. *records (if not null) gets one entry per image;
// progress (if set) is called after each image with (done, total). InputError when an image cannot be read or
// the sizes differ (naming the file).
CalibrationData ObservationsFromImages(const std::vector<std::filesystem::path>& images,
                                       const CalibrationPattern& pattern, const CalibrationModel& model,
                                       const std::string& camera_id, const ImageObservationOptions& options = {},
                                       std::vector<ImageDetectionRecord>* records = nullptr,
                                       const std::function<void(int, int)>& progress = {});

}  // namespace lightcap::calib
