// Calibration input from a session folder (docs/formats.md "Session folder"): the studio's cameras and pattern, the
// pattern detections of the calibration phase in log/*.lclog, and the principal camera's images.
//
//   const session::SessionPaths paths(dir);
//   SessionInputReport report;
//   CalibrationData data = ReadSessionObservations(paths, session::ReadSessionStudio(paths), {}, &report);
//
// Views: every unit sends one FeatureFrame per pattern view of the calibration phase, all at the same capture time
// (docs/formats.md "Calibration phase"), so the calibration-phase frames, ordered by capture time, are cut into views
// where consecutive capture times are more than view_gap_s apart; view k is the k-th group. The principal camera's
// detections come from the log (pseudo-unit "principal") or, when the log has none, from its images
// calib/images/<id>/view_NNNN.png (NNNN = view index), detected with common/pattern.
// World frame: the floor view's pattern frame (docs/formats.md "World frame": T_world_pattern = identity).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/pattern/pattern_detector.h"
#include "common/session/session_folder.h"
#include "common/studio/studio.h"
#include "host/calib/calibration_data.h"

namespace lightcap::calib {

struct SessionInputOptions {
  // Index of the floor view among the calibration views (the scenario's calibration.floor_view_index, 0 by
  // default); nullopt: no floor view, the world is the first camera's frame.
  std::optional<int> floor_view = 0;
  // Detections that do not state their σ (sigma_px 0) get this (pixels per coordinate).
  double default_sigma_px = 0.5;
  // Frames whose capture times differ by less than this belong to the same view (seconds). The units' clocks agree
  // to well under a millisecond (PTP/chrony) and views are ≥ 0.5 s apart.
  double view_gap_s = 0.1;
  PatternDetectorOptions detector;  // for the principal camera's images
  bool Check(std::string* why) const;
};

struct SessionInputReport {
  int views = 0;
  int feature_frames = 0;          // calibration-phase FeatureFrames read
  int detections = 0;              // of them with a pattern
  int image_detections = 0;        // principal images with a pattern found
  int images = 0;                  // principal images read
  std::vector<std::string> notes;  // ignored frames and why, missing images, views a camera missed, ...
  // One line when some camera sent no frame for some view (its unit joined late or restarted), else empty.
  std::string missing;
  std::string log_summary;         // SessionLogReader::Summary()
};

// Builds the calibration input: one camera per witness and principal camera of `studio` (its model and image
// size; the probe camera is not calibrated here), the pattern's object points, the views and observations above,
// and the floor view as world reference (placed by the cameras that saw it). Per camera the views it saw, did not
// see and sent no frame for (data.coverage, with a note for each camera that missed some); a camera that saw no
// view and missed some (its unit joined late, restarted or never connected) is left out (data.left_out), not an
// error. Views are numbered in time order over the frames present: a view no unit sent a frame for is not in the
// log at all and shifts the numbers after it (serve begins the phase when every unit is there, docs/serve.md).
// InputError (naming the file, unit or view) when the log cannot be read, there is no calibration view at all, or
// the floor view is seen by no camera (the line says which cameras sent no frame for it).
CalibrationData ReadSessionObservations(const session::SessionPaths& paths, const Studio& studio,
                                        const SessionInputOptions& options, SessionInputReport* report);

}  // namespace lightcap::calib
