// IES LM-63-2002 writer (docs/exports.md "IES").
#include "host/export/ies_writer.h"

#include <cmath>
#include <cstdio>
#include <vector>
#include <numbers>

#include "common/io/text_file.h"

namespace lightcap::exporter {
namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::string IesText(const ExportLight& light, const std::string& session_name, bool photometric) {
  CheckFinite(light);
  const double deg = std::numbers::pi / 180.0;
  std::string t = "IESNA:LM-63-2002\n";
  t += "[TEST] lightcap " LIGHTCAP_VERSION ", session " + session_name + "\n";
  t += "[MANUFAC] lightcap (measured)\n";
  t += "[LUMCAT] " + light.id + "\n";
  t += "[LUMINAIRE] estimated light " + light.id + " of " + session_name + ": beam angle " +
       Number(light.beam_angle_deg) + " deg, cut-off " + Number(light.cutoff_rad / deg) + " deg\n";
  t += std::string("[_LIGHTCAP_UNITS] ") + (photometric ? "candela" : "relative") + "\n";
  t += "TILT=NONE\n";
  // The vertical angles: every degree, plus the cut-off φ0 where I reaches 0 with a kink (a reader
  // interpolates linearly: without φ0 in the table it would round the kink off by up to ~1 % of the peak).
  std::vector<double> angles;
  const double cutoff_deg = std::round(light.cutoff_rad / deg * 1e4) / 1e4;
  for (int k = 0; k <= 180; ++k) {
    if (cutoff_deg > k - 1 && cutoff_deg < k && std::abs(cutoff_deg - std::round(cutoff_deg)) > 1e-4)
      angles.push_back(cutoff_deg);
    angles.push_back(k);
  }
  // lamps, lumens per lamp (-1: absolute photometry), multiplier, vertical angles, horizontal angles,
  // photometric type (1 = C), units (2 = metres), width, length, height (0: a point).
  t += "1 -1 1 " + std::to_string(angles.size()) + " 1 1 2 0 0 0\n";
  t += "1 1 0\n";  // ballast factor, future use, input watts
  const auto list = [&t, &angles](auto value_of) {
    for (std::size_t k = 0; k < angles.size(); ++k)
      t += value_of(angles[k]) + (k % 10 == 9 || k + 1 == angles.size() ? "\n" : " ");
  };
  list([](double a) { return Number(a); });
  t += "0\n";
  list([&](double a) { return Number(a == cutoff_deg ? 0.0 : light.IntensityAt(a * deg)); });
  return t;
}

std::vector<std::filesystem::path> WriteIesFiles(const ExportScene& scene, const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> written;
  for (const ExportLight& l : scene.lights) {
    const std::filesystem::path path = dir / (l.id + ".ies");
    WriteTextFileAtomically(path, IesText(l, scene.session_name, scene.photometric));
    written.push_back(path);
  }
  return written;
}

}  // namespace lightcap::exporter
