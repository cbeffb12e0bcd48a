// USD text writer (docs/exports.md "USD").
#include "host/export/usd_writer.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "common/io/text_file.h"
#include "host/export/export_frames.h"

namespace lightcap::exporter {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// Film-back width of the exported cameras (USD's lens/filmback units, millimetres in every DCC): only the ratios
// focal/aperture matter.
constexpr double kApertureMm = 36.0;

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// A USD prim name: [A-Za-z_][A-Za-z0-9_]*; studio ids may hold '-' and '.', which become '_'.
std::string PrimName(const std::string& id) {
  std::string n = id;
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_') ch = '_';
  if (n.empty() || std::isdigit(static_cast<unsigned char>(n[0]))) n = "_" + n;
  return n;
}

std::string Vec3(const Eigen::Vector3d& v) { return "(" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + ")"; }

// USD's row-vector transform: rows are the images of the local axes, the last row the translation.
std::string Transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  std::string s = "( ";
  for (int r = 0; r < 3; ++r)
    s += "(" + Num(R(0, r)) + ", " + Num(R(1, r)) + ", " + Num(R(2, r)) + ", 0), ";
  return s + "(" + Num(t.x()) + ", " + Num(t.y()) + ", " + Num(t.z()) + ", 1) )";
}

std::string Light(const ExportLight& l, bool photometric, const std::string& ies_folder) {
  CheckFinite(l);
  const double r = kUsdLightRadiusM;
  const double nits = l.intensity / (std::numbers::pi * r * r);
  std::string s;
  s += "        def SphereLight \"" + PrimName(l.id) + "\" (\n";
  s += "            prepend apiSchemas = [\"ShapingAPI\"]\n";
  s += "            customData = {\n                dictionary lightcap = {\n";
  s += "                    double k1 = " + Num(l.k1) + "\n";
  s += "                    double k1_sigma = " + Num(l.k1_sigma) + "\n";
  s += "                    double k2 = " + Num(l.k2) + "\n";
  s += "                    double k2_sigma = " + Num(l.k2_sigma) + "\n";
  s += "                    double cutoff_half_angle_deg = " + Num(l.cutoff_rad / kDeg) + "\n";
  s += "                    double beam_angle_deg = " + Num(l.beam_angle_deg) + "\n";
  s += "                    double beam_angle_sigma_deg = " + Num(l.beam_angle_sigma_deg) + "\n";
  s += "                    double3 position_sigma_m = " + Vec3(l.position_sigma_m) + "\n";
  s += "                    double direction_sigma_deg = " + Num(l.direction_sigma_deg) + "\n";
  s += "                    double peak_intensity = " + Num(l.intensity) + "\n";
  s += std::string("                    string intensity_units = \"") + (photometric ? "candela" : "relative") + "\"\n";
  s += "                    double cone_fit_rms = " + Num(l.cone.rms) + "\n";
  s += "                    int num_probes = " + std::to_string(l.num_probes) + "\n";
  s += "                }\n            }\n";
  s += "            variants = {\n                string shaping = \"ies\"\n            }\n";
  s += "            prepend variantSets = \"shaping\"\n        )\n        {\n";
  s += "            float inputs:intensity = " + Num(nits) + "\n";
  s += "            float inputs:exposure = 0\n";
  s += "            bool inputs:normalize = 0\n";
  s += "            float inputs:radius = " + Num(r) + "\n";
  s += "            color3f inputs:color = (1, 1, 1)\n";
  s += "            matrix4d xformOp:transform = " +
       Transform(LightRotation(l.direction).toRotationMatrix(), l.position_m) + "\n";
  s += "            uniform token[] xformOpOrder = [\"xformOp:transform\"]\n";
  s += "            variantSet \"shaping\" = {\n";
  s += "                \"cone\" {\n";
  s += "                    float inputs:shaping:cone:angle = " + Num(l.cone.outer_rad / kDeg) + "\n";
  s += "                    float inputs:shaping:cone:softness = " +
       Num((l.cone.outer_rad - l.cone.inner_rad) / l.cone.outer_rad) + "\n";
  s += "                }\n";
  s += "                \"ies\" {\n";
  s += "                    float inputs:shaping:cone:angle = " + Num(std::min(180.0, l.cutoff_rad / kDeg)) + "\n";
  s += "                    float inputs:shaping:cone:softness = 0\n";
  s += "                    asset inputs:shaping:ies:file = @./" + ies_folder + "/" + l.id + ".ies@\n";
  s += "                    bool inputs:shaping:ies:normalize = 1\n";
  s += "                }\n            }\n        }\n";
  return s;
}

std::string Camera(const ExportCamera& c) {
  const double* p = c.intrinsics.params.data();  // fx fy cx cy ...
  const double w = c.intrinsics.width, h = c.intrinsics.height;
  const double focal = kApertureMm * p[0] / w;  // so that horizontalAperture / focal = w / fx
  const double v_aperture = focal * h / p[1];
  const double h_offset = ((w - 1) / 2 - p[2]) / p[0] * focal;  // the window's centre off the optical axis
  const double v_offset = (p[3] - (h - 1) / 2) / p[1] * focal;  // y up in USD, down in OpenCV
  std::string s = "        def Camera \"" + PrimName(c.id) + "\" (\n            customData = {\n";
  s += "                string lightcap_id = \"" + c.id + "\"\n";
  s += "                string lightcap_role = \"" + c.role + "\"\n";
  s += "                string lightcap_model = \"pinhole_brown_conrady\"\n";
  s += "                double[] lightcap_params = [";
  for (std::size_t k = 0; k < c.intrinsics.params.size(); ++k) s += (k ? ", " : "") + Num(c.intrinsics.params[k]);
  s += "]\n            }\n        )\n        {\n";
  s += "            float focalLength = " + Num(focal) + "\n";
  s += "            float horizontalAperture = " + Num(kApertureMm) + "\n";
  s += "            float verticalAperture = " + Num(v_aperture) + "\n";
  s += "            float horizontalApertureOffset = " + Num(h_offset) + "\n";
  s += "            float verticalApertureOffset = " + Num(v_offset) + "\n";
  s += "            float2 clippingRange = (0.05, 100000)\n";
  s += "            token projection = \"perspective\"\n";
  s += "            matrix4d xformOp:transform = " +
       Transform(GraphicsCameraRotation(c.T_world_cam.rotation.toRotationMatrix()), c.T_world_cam.translation) + "\n";
  s += "            uniform token[] xformOpOrder = [\"xformOp:transform\"]\n        }\n";
  return s;
}

}  // namespace

std::string UsdaText(const ExportScene& scene, const std::string& ies_folder) {
  std::string s = "#usda 1.0\n(\n    defaultPrim = \"lightcap\"\n    doc = \"lightcap " LIGHTCAP_VERSION
                  ": lights of session " + scene.session_name + "\"\n    metersPerUnit = 1\n    upAxis = \"Z\"\n)\n\n";
  s += "def Xform \"lightcap\"\n{\n    def Scope \"Lights\"\n    {\n";
  for (const ExportLight& l : scene.lights) s += Light(l, scene.photometric, ies_folder);
  s += "    }\n\n    def Scope \"Cameras\"\n    {\n";
  for (const ExportCamera& c : scene.cameras) s += Camera(c);
  s += "    }\n}\n";
  return s;
}

void WriteUsda(const ExportScene& scene, const std::string& ies_folder, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, UsdaText(scene, ies_folder));
}

}  // namespace lightcap::exporter
