// One probe capture (a single exposure or an exposure bracket) from the probe DSLR into a session folder (issue 9;
// docs/capture.md "Camera control"): what `lightcap probe capture` runs, and what a live service reuses.
//
// Procedure: ISO and aperture set first (when asked), then per exposure k the shutter speed set to the choice
// nearest the requested time and read back, and one capture; after the last exposure every image is downloaded
// (in that order, so the rig's still window holds only the exposures) and deleted from the camera when the
// camlib can delete (a captured file only; Directory Browse cannot capture).
//
// Files: probes/probe_NNNN_bK.<ext> (a bracket, K = 0, 1, …) or probes/probe_NNNN.<ext> (one exposure); for a
// hand-eye station handeye/capture_NNNN_bK.<ext> / handeye/capture_NNNN.<ext>; <ext> is the camera file's
// extension in lower case (".jpg", ".nef").
//
// Timestamp: capture_timestamp_ns = the midpoint of [host CLOCK_REALTIME just before the first exposure's
// gp_camera_capture call, just after the last one returned]. The shutter opens somewhere inside each call (after
// the body's own latency), so the true exposure midpoint is within ±span/2 of it; the registration window
// (lightcap register --window, default 0.5 s) must cover the span, which the result reports.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/session/probe_files.h"
#include "host/probe/gphoto_camera.h"
#include "proto/lightcap/v1/session.pb.h"

namespace lightcap::probe {

enum class CapturePurpose { kLights, kHandEye };

struct ProbeCaptureRequest {
  int index = 0;  // probe (or station) index: the file names' NNNN
  CapturePurpose purpose = CapturePurpose::kLights;
  std::vector<double> bracket_s;  // requested exposure times; empty = one exposure at the current setting
  std::string iso;                // an ISO choice as the body writes it ("100"); empty = leave as is
  double aperture_f = 0;          // f-number (8 for f/8); 0 = leave as is
};

// What the capture did: the data of captures.yaml and of the session log's ProbeCaptureEvent.
struct ProbeCaptureResult {
  int index = 0;
  CapturePurpose purpose = CapturePurpose::kLights;
  int64_t capture_timestamp_ns = 0;      // see the file comment
  int64_t span_ns = 0;                   // first capture call's start to the last one's end
  std::vector<std::string> image_files;  // relative to the session folder, '/' separators
  std::vector<double> exposure_times_s;  // one per file: the time read back from the body after setting it
  std::vector<std::string> notes;        // one line per adjustment ("1/3000 s: nearest choice 1/3200 (0.09 stop)")
};

// Runs the capture into `session_root` (its probes/ or handeye/ folder is created when missing). Throws
// CameraError for the camera's failures (kUnsupported when the body has no shutter speed setting to record the
// exposure time from), InputError for input the body refuses (an ISO or aperture it does not offer).
ProbeCaptureResult CaptureProbe(GphotoCamera& camera, const std::filesystem::path& session_root,
                                const ProbeCaptureRequest& request);

// The session-relative file name of exposure `bracket` (−1: a single exposure) of capture `index`.
std::string ProbeImageName(CapturePurpose purpose, int index, int bracket, const std::string& extension);

// The captures.yaml entry and the session log's event of a result.
session::ProbeCapture ToProbeCapture(const ProbeCaptureResult& result);
v1::ProbeCaptureEvent ToProbeCaptureEvent(const ProbeCaptureResult& result);

}  // namespace lightcap::probe
