// lightcap import: recordings made without edge units → a session folder (docs/import.md).
//
//   std::vector<ImportedCamera> cams = DetectSynchronisedFolders({{"left", "L/"}, {"right", "R/"}}, pattern, {});
//   RequirePatternFound(cams, pattern);
//   const Studio studio = BuildStudio(cams, pattern, PinholeBrownConrady{});
//   const ImportSummary s = WriteImportedSession("session/", studio, cams, false);
//
// The images go through DetectPattern (common/pattern), the detector the edge units run; the log is written with
// session::SessionLogWriter, the writer `lightcap serve` records with, as a live calibration phase: a UnitHello per
// camera, PHASE_CALIBRATION begin, one FeatureFrame per camera per view at capture time (view + 1) s, the phase end.
// Host style: bad input throws InputError, one line naming the file or folder and the cause.
#pragma once

#include <Eigen/Core>

#include <cstdint>

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/base/error.h"
#include "common/camera/camera_model.h"
#include "common/pattern/pattern_detector.h"
#include "common/studio/studio.h"

namespace lightcap::import {

// One camera of an import: its detection in every view (found = false: the pattern was not seen in that view).
struct ImportedCamera {
  std::string id;
  std::filesystem::path source;      // the folder or detection file (for messages)
  std::filesystem::path first_file;  // the first image (folders), else the detection file
  int width = 0;                     // pixels; 0 = not known (detection files without --size)
  int height = 0;
  std::vector<PatternDetection> views;
  // Per view: false when the camera has no frame for it (a video that does not cover the view's instant); empty =
  // a frame for every view.
  std::vector<bool> has_frame;
  int num_moving = 0;  // videos: detections dropped because the pattern moved between two frames
  int NumFound() const;
  bool HasFrame(std::size_t view) const { return has_frame.empty() || has_frame[view]; }
};

// "1920x1080" (width x height).
std::string SizeText(int width, int height);
// "6x9 chessboard", "11x8 asymmetric circles": rows x cols as --pattern writes them.
std::string PatternText(const CalibrationPattern& pattern);
// A .png/.jpg/.jpeg/.tif/.tiff file name (any case).
bool IsImageFile(const std::filesystem::path& path);
// The one-line input error of an import naming `file`.
InputError FileError(const std::filesystem::path& file, const std::string& problem);

// (camera id, folder or file), in the order given on the command line.
using CameraSources = std::vector<std::pair<std::string, std::filesystem::path>>;

// Called after every image of a camera: `done` of `total`, `found` of them with the pattern.
using ImportProgress = std::function<void(const std::string& camera, int done, int total, int found)>;

// The PNG/JPEG/TIFF files of `folder` (extension in any case), sorted by file name. InputError when the folder
// cannot be listed or holds no image.
std::vector<std::filesystem::path> ListImages(const std::filesystem::path& folder);

// Detects `pattern` in every image of every folder: image k of each folder is view k. InputError (before any
// detection) when the folders hold different numbers of images; for an image that cannot be decoded; for images of
// one camera with different sizes.
std::vector<ImportedCamera> DetectSynchronisedFolders(const CameraSources& folders, const CalibrationPattern& pattern,
                                                      const ImportProgress& progress,
                                                      const PatternDetectorOptions& options = {});

// Reads OpenCV's multiview detection files (docs/import.md): node frame_<i> of every file is view i; the views are
// the union of every file's frame indices, ascending, and a camera without a node for a view did not see the
// pattern then. width/height: the image size (the files state none; 0 = unknown). InputError naming the file for
// a file OpenCV cannot parse, one without any frame_<i> node, a frame whose point count is not the pattern's.
std::vector<ImportedCamera> ReadOpenCvMultiview(const CameraSources& files, const CalibrationPattern& pattern,
                                                int width, int height);

// InputError when some camera never saw the pattern: "FOLDER: the 6x9 chessboard was never found in camera right's
// 13 images (pattern found per camera: left 13 of 13, right 0 of 13)".
void RequirePatternFound(const std::vector<ImportedCamera>& cameras, const CalibrationPattern& pattern);

// The studio when none is given: one witness camera per imported camera (in order), `model`, its image size, no
// parameters and no pose; `pattern`. InputError when a camera's size is unknown (detection files without --size).
Studio BuildStudio(const std::vector<ImportedCamera>& cameras, const CalibrationPattern& pattern,
                   const CameraModel& model);

// Checks that every imported camera is a witness or principal camera of `studio` with the images' size (when
// known; unknown sizes are taken from the studio). InputError naming the file and the camera otherwise.
void MatchStudio(const Studio& studio, const std::filesystem::path& studio_file, std::vector<ImportedCamera>* cameras);

struct ImportSummary {
  int views = 0;
  int detections = 0;
  uint64_t records = 0;
};

// Writes the session folder `out` (session::PrepareSessionFolder: a non-empty folder is refused unless
// `replace_existing`): session.yaml (live), studio.yaml (SaveStudio(studio)), log/features.lclog.
// view_times_ns: each view's instant (ascending, ≥ 0), logged at that time + 1 s; empty: view k at (k + 1) s. A
// camera without a frame for a view (HasFrame false) logs none for it.
ImportSummary WriteImportedSession(const std::filesystem::path& out, const Studio& studio,
                                   const std::vector<ImportedCamera>& cameras, bool replace_existing,
                                   const std::vector<int64_t>& view_times_ns = {});

}  // namespace lightcap::import
