// lightcap report: one self-contained HTML page about a session's lights (docs/report.md) — the calibration
// residuals, the studio plan with cones and σ ellipses, the fall-off fits, the paper's table and the floor's
// illuminance (against the truth's for simulated sessions). PNG plots embedded as data: URIs, inline CSS, no script
// and no external resource.
//
//   const LightReport r = BuildLightReport(ReadReportInputs(session_dir, session_dir / "out/lights.json"));
//   WriteTextFileAtomically(session_dir / "out/report.html", r.html);
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "host/report/floor_illuminance.h"
#include "host/report/report_inputs.h"

namespace lightcap::report {

inline constexpr const char* kReportFile = "report.html";
inline constexpr double kFloorCellM = 0.02;  // the illuminance maps' cells

// One embedded plot: its element id (`plot-…`), caption and PNG bytes.
struct ReportPlot {
  std::string id, caption;
  std::vector<unsigned char> png;
};

struct LightReport {
  std::string title;  // the page's <title>
  std::string html;
  std::vector<ReportPlot> plots;  // in page order
  int lights_drawn = 0;           // lights in the plots and maps
  int lights_not_drawn = 0;       // listed only (status not ok, or numbers missing)
  bool photometric = false;       // maps in lux; relative otherwise
  FloorGrid grid;
  double peak_illuminance = 0.0;          // of the estimated map (lux or relative)
  std::optional<MapDifference> vs_truth;  // simulated sessions
};

// The page and its plots. Never NaN in the text (absent numbers are "–").
LightReport BuildLightReport(const ReportInputs& in);

// "<id>: …" one-line summary of what the page holds, for the CLI.
std::string ReportSummaryLine(const LightReport& r);

}  // namespace lightcap::report
