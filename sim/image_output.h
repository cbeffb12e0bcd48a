// The images level of the simulator: renders and writes calibration views, witness capture frames and probe
// images of a generated studio through sim/render/.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "sim/features.h"
#include "sim/scenario.h"
#include "sim/studio_generator.h"

namespace lightcap::sim {

// Per probe, the files its ProbeCaptureEvent and captures.yaml name (the HDR file, and brackets when
// probe_exposure.exposure_times_s is given), relative to the session folder. Pure: nothing is rendered.
std::vector<ProbeCaptureFiles> PlannedProbeFiles(const Scenario& scenario, const GeneratedStudio& generated);

// Called after every image with (stage, done, total).
using ImageProgress = std::function<void(const char* stage, int done, int total)>;

// Renders and writes, under paths.root():
//   calib/images/<camera>/view_NNNN.png        every witness and principal camera, every view (BGR, sRGB)
//   probes/witness/<camera>/capture_NNNN.png   every witness camera at every probe capture (rig markers)
//   probes/probe_NNNN.hdr|.exr (+ _bK.png)     every probe: lamps as emitters of exact blob brightness
//   handeye/capture_NNNN.png                   the probe's 8-bit view of the standing pattern at every station
// Appends each written file (relative path) to *files. Seeds derive from scenario.seed per image, so output is
// byte-identical for a seed. InputError when a file cannot be written.
void WriteImages(const Scenario& scenario, const GeneratedStudio& generated, const session::SessionPaths& paths,
                 const std::vector<ProbeCaptureFiles>& probe_files, const ImageProgress& progress,
                 std::vector<std::string>* files);

}  // namespace lightcap::sim
