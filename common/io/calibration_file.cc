// Calibration files through cv::FileStorage: writers, strict readers, the OpenCV sample layout.
#include "common/io/calibration_file.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <ctime>
#include <functional>
#include <new>
#include <stdexcept>

#include "common/base/error.h"
#include "common/io/filestorage_reader.h"
#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"

namespace lightcap {
namespace {

constexpr int kMaxImageSide = 100000;

// A problem found in a calibration before writing or after reading: node path and text.
using Problem = StudioProblem;

std::string Index(std::string_view base, std::size_t i) { return std::string(base) + "[" + std::to_string(i) + "]"; }

std::string JoinPath(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// Shortest text that reads back as the same double: for messages.
std::string Num(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(v);
}

std::string ModelDistortionText(const CameraModel& model) {
  const std::string_view order = CameraParamOrder(model);
  return std::string(order.substr(std::string_view("fx fy cx cy ").size()));
}

// --- Rules shared by writers and readers -------------------------------------------------------------------

std::optional<Problem> IntrinsicsProblem(const CameraIntrinsics& in, const std::string& base) {
  if (in.width < 1 || in.width > kMaxImageSide) {
    return Problem{JoinPath(base, "image_width"), "must be in [1, 100000] px, got " + std::to_string(in.width)};
  }
  if (in.height < 1 || in.height > kMaxImageSide) {
    return Problem{JoinPath(base, "image_height"), "must be in [1, 100000] px, got " + std::to_string(in.height)};
  }
  const std::size_t n = static_cast<std::size_t>(CameraModelNumParams(in.model));
  if (in.params.size() != n) {
    return Problem{JoinPath(base, "params"), "expected " + std::to_string(n) + " parameters (" +
                                                 std::string(CameraParamOrder(in.model)) + "), got " +
                                                 std::to_string(in.params.size())};
  }
  for (double p : in.params) {
    if (!std::isfinite(p)) return Problem{JoinPath(base, "params"), "parameters must be finite"};
  }
  if (!(in.params[0] > 0.0) || !(in.params[1] > 0.0)) {
    return Problem{JoinPath(base, "camera_matrix"),
                   "fx and fy must be > 0 px, got " + Num(in.params[0]) + " and " + Num(in.params[1])};
  }
  return std::nullopt;
}

std::optional<Problem> JointCovarianceProblem(const MultiCameraCalibration& calibration) {
  if (!calibration.joint_covariance) return std::nullopt;
  const Eigen::MatrixXd& c = *calibration.joint_covariance;
  const int n = calibration.JointCovarianceOffset(calibration.cameras.size());
  if (c.rows() != n || c.cols() != n) {
    return Problem{"joint_covariance", "expected a " + std::to_string(n) + "x" + std::to_string(n) +
                                           " matrix (6 + intrinsics per camera), got " + std::to_string(c.rows()) +
                                           "x" + std::to_string(c.cols())};
  }
  if (!c.allFinite()) return Problem{"joint_covariance", "values must be finite"};
  const double scale = std::max(1e-300, c.diagonal().cwiseAbs().maxCoeff());
  if ((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return Problem{"joint_covariance", "not symmetric"};
  if (n > 0 && c.diagonal().minCoeff() < 0.0) return Problem{"joint_covariance", "negative variance on the diagonal"};
  return std::nullopt;
}

std::optional<Problem> CalibrationProblem(const MultiCameraCalibration& calibration) {
  for (std::size_t i = 0; i < calibration.cameras.size(); ++i) {
    const CalibratedCamera& cam = calibration.cameras[i];
    const std::string base = Index("cameras", i);
    if (cam.id.empty()) return Problem{base + ".id", "must not be empty"};
    for (std::size_t j = 0; j < i; ++j) {
      if (calibration.cameras[j].id == cam.id) {
        return Problem{base + ".id", "duplicate camera id '" + cam.id + "' (also cameras[" + std::to_string(j) + "])"};
      }
    }
    if (auto p = IntrinsicsProblem(cam.intrinsics, base)) return p;
    if (std::string why; !IsValidPose(cam.T_world_cam, &why)) return Problem{base + ".T_world_cam", why};
    if (!cam.intrinsics_sigma.empty()) {
      if (cam.intrinsics_sigma.size() != cam.intrinsics.params.size()) {
        return Problem{base + ".intrinsics_sigma", "expected " + std::to_string(cam.intrinsics.params.size()) +
                                                       " values (one per parameter), got " +
                                                       std::to_string(cam.intrinsics_sigma.size())};
      }
      for (double s : cam.intrinsics_sigma) {
        if (!std::isfinite(s) || s < 0.0) return Problem{base + ".intrinsics_sigma", "values must be finite and ≥ 0"};
      }
    }
    if (cam.pose_sigma && (!cam.pose_sigma->allFinite() || cam.pose_sigma->minCoeff() < 0.0)) {
      return Problem{base + ".pose_sigma", "values must be finite and ≥ 0"};
    }
    if (cam.rms_px && (!std::isfinite(*cam.rms_px) || *cam.rms_px < 0.0)) {
      return Problem{base + ".rms_px", "must be finite and ≥ 0, got " + Num(*cam.rms_px)};
    }
    if (cam.num_observations && *cam.num_observations < 0) {
      return Problem{base + ".num_observations", "must be ≥ 0, got " + std::to_string(*cam.num_observations)};
    }
  }
  return JointCovarianceProblem(calibration);
}

// --- Writing -------------------------------------------------------------------------------------------------

// OpenCV's formatter writes −0 as "0.": store +0 deliberately so that what is written is what reads back.
double NoNegativeZero(double v) { return v == 0.0 ? 0.0 : v; }

cv::Mat CameraMatrix(const CameraIntrinsics& in) {
  const std::vector<double>& p = in.params;
  return (cv::Mat_<double>(3, 3) << NoNegativeZero(p[0]), 0.0, NoNegativeZero(p[2]), 0.0, NoNegativeZero(p[1]),
          NoNegativeZero(p[3]), 0.0, 0.0, 1.0);
}

// The distortion part of params as a rows x cols CV_64F matrix (1 x N or N x 1).
cv::Mat Distortion(const CameraIntrinsics& in, bool as_column) {
  const int n = static_cast<int>(in.params.size()) - 4;
  cv::Mat d(as_column ? n : 1, as_column ? 1 : n, CV_64F);
  for (int i = 0; i < n; ++i) d.at<double>(i) = NoNegativeZero(in.params[static_cast<std::size_t>(4 + i)]);
  return d;
}

cv::Mat RowVector(const double* data, int n) {
  cv::Mat m(1, n, CV_64F);
  for (int i = 0; i < n; ++i) m.at<double>(i) = NoNegativeZero(data[i]);
  return m;
}

// Runs `body` on an in-memory YAML FileStorage and writes the result to `path` atomically.
void WriteFileStorage(const std::filesystem::path& path, const std::function<void(cv::FileStorage&)>& body) {
  std::string text;
  try {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    body(fs);
    text = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw InputError({path.string(), 0, ""}, "cv::FileStorage could not write: " + e.err);
  }
  WriteTextFileAtomically(path, text);
}

// --- Reading -------------------------------------------------------------------------------------------------

// Checked access to the nodes of one FileStorage file; every failure names the file and the node.
class NodeReader {
 public:
  explicit NodeReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& problem) const {
    throw InputError({file_, 0, field}, problem);
  }

  static bool Absent(const cv::FileNode& node) { return node.empty() || node.isNone(); }

  // Fails on a node name not in `known`, suggesting the closest one.
  void CheckKeys(const cv::FileNode& map, const std::string& path, const std::vector<std::string>& known) const {
    if (!map.isMap()) Fail(path, "expected a map of nodes");
    for (const std::string& key : map.keys()) {
      if (std::find(known.begin(), known.end(), key) != known.end()) continue;
      const std::string hint = ClosestName(key, known);
      std::string all;
      for (const std::string& k : known) all += (all.empty() ? "" : ", ") + k;
      Fail(Join(path, key), "unknown node '" + key + "' (" + (hint.empty() ? "" : "did you mean '" + hint + "'? ") +
                                "known: " + all + ")");
    }
  }

  std::string String(const cv::FileNode& node, const std::string& field) const {
    Require(node, field);
    if (!node.isString()) Fail(field, "expected text");
    return node.string();
  }
  int Int(const cv::FileNode& node, const std::string& field) const {
    Require(node, field);
    if (!node.isInt()) Fail(field, "expected an integer");
    return static_cast<int>(node);
  }
  double Real(const cv::FileNode& node, const std::string& field) const {
    Require(node, field);
    if (!node.isReal() && !node.isInt()) Fail(field, "expected a number");
    const double v = static_cast<double>(node);
    if (!std::isfinite(v)) Fail(field, "expected a finite number");
    return v;
  }
  // An opencv-matrix of any numeric type with one channel, as CV_64F with finite entries.
  cv::Mat Matrix(const cv::FileNode& node, const std::string& field) const {
    Require(node, field);
    return ReadFileStorageMatrix(node, file_, field);
  }
  // A 1 x n or n x 1 matrix as a vector.
  std::vector<double> Vector(const cv::FileNode& node, const std::string& field) const {
    const cv::Mat m = Matrix(node, field);
    if (m.rows != 1 && m.cols != 1) Fail(field, "expected a 1xN or Nx1 matrix, got " + Size(m));
    return std::vector<double>(m.begin<double>(), m.end<double>());
  }

  static std::string Size(const cv::Mat& m) { return std::to_string(m.rows) + "x" + std::to_string(m.cols); }
  static std::string Join(const std::string& path, const std::string& key) { return JoinPath(path, key); }

 private:
  void Require(const cv::FileNode& node, const std::string& field) const {
    if (Absent(node)) Fail(field, "missing required node");
  }
  std::string file_;
};


// K = [fx 0 cx; 0 fy cy; 0 0 1] and the model's distortion vector → params; `base` names the camera's node.
CameraIntrinsics ReadIntrinsics(const NodeReader& r, const cv::FileNode& node, const std::string& base,
                                const CameraModel& model) {
  CameraIntrinsics in;
  in.model = model;
  in.width = r.Int(node["image_width"], NodeReader::Join(base, "image_width"));
  in.height = r.Int(node["image_height"], NodeReader::Join(base, "image_height"));
  const std::string k_field = NodeReader::Join(base, "camera_matrix");
  const cv::Mat k = r.Matrix(node["camera_matrix"], k_field);
  if (k.rows != 3 || k.cols != 3) r.Fail(k_field, "expected a 3x3 matrix, got " + NodeReader::Size(k));
  if (k.at<double>(0, 1) != 0.0) {
    r.Fail(k_field, "skew K[0][1] = " + Num(k.at<double>(0, 1)) + " is not supported (lightcap models have none)");
  }
  if (k.at<double>(1, 0) != 0.0 || k.at<double>(2, 0) != 0.0 || k.at<double>(2, 1) != 0.0 ||
      k.at<double>(2, 2) != 1.0) {
    r.Fail(k_field, "expected [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  const std::string d_field = NodeReader::Join(base, "distortion_coefficients");
  std::vector<double> d = r.Vector(node["distortion_coefficients"], d_field);
  const std::size_t want = static_cast<std::size_t>(CameraModelNumParams(model)) - 4;
  const std::string order = ModelDistortionText(model);
  const bool rational = std::holds_alternative<PinholeRational>(model);
  if (std::holds_alternative<PinholeBrownConrady>(model) || rational) {
    if (!rational && d.size() == 4) d.push_back(0.0);  // OpenCV's 4-coefficient form: k3 = 0
    // OpenCV's longer vectors (8: rational, 12: + thin prism, 14: + tilt) whose extra terms are all zero.
    if (d.size() > want && (d.size() == 8 || d.size() == 12 || d.size() == 14)) {
      for (std::size_t i = want; i < d.size(); ++i) {
        if (d[i] != 0.0) {
          r.Fail(d_field, "coefficient " + std::to_string(i) + " = " + Num(d[i]) + " is not zero: OpenCV's " +
                              (i < 8 ? "rational terms need model pinhole_rational"
                                     : "thin-prism and tilt terms are not supported") +
                              " (" + std::string(CameraModelName(model)) + " has " + order + ")");
        }
      }
      d.resize(want);
    }
  }
  if (d.size() != want) {
    r.Fail(d_field, "expected " + std::to_string(want) + " coefficients (" + order + ") for " +
                        std::string(CameraModelName(model)) + ", got " + std::to_string(d.size()));
  }
  in.params = {k.at<double>(0, 0), k.at<double>(1, 1), k.at<double>(0, 2), k.at<double>(1, 2)};
  in.params.insert(in.params.end(), d.begin(), d.end());
  if (auto p = IntrinsicsProblem(in, base)) r.Fail(p->field, p->problem);
  return in;
}

MultiCameraCalibration ParseMulti(const cv::FileStorage& fs, const std::string& file) {
  const NodeReader r(file);
  const cv::FileNode root = fs.root();
  if (!root.isMap()) r.Fail("", "the top level must be a map of nodes (format, num_cameras, cameras)");
  const std::string format = r.String(root["format"], "format");
  if (format != kCalibrationFormat) {
    r.Fail("format", "expected '" + std::string(kCalibrationFormat) + "', got '" + format + "'");
  }
  r.CheckKeys(root, "", {"format", "num_cameras", "cameras", "joint_covariance"});
  const int num_cameras = r.Int(root["num_cameras"], "num_cameras");
  const cv::FileNode cameras = root["cameras"];
  if (NodeReader::Absent(cameras)) r.Fail("cameras", "missing required node");
  if (!cameras.isSeq()) r.Fail("cameras", "expected a sequence of camera maps");
  if (static_cast<int>(cameras.size()) != num_cameras) {
    r.Fail("num_cameras",
           "says " + std::to_string(num_cameras) + " but cameras holds " + std::to_string(cameras.size()));
  }
  MultiCameraCalibration out;
  for (int i = 0; i < static_cast<int>(cameras.size()); ++i) {
    const cv::FileNode node = cameras[i];
    const std::string base = Index("cameras", static_cast<std::size_t>(i));
    r.CheckKeys(node, base,
                {"id", "role", "model", "image_width", "image_height", "camera_matrix", "distortion_coefficients",
                 "T_world_cam", "intrinsics_sigma", "pose_sigma", "rms_px", "num_observations"});
    CalibratedCamera cam;
    cam.id = r.String(node["id"], base + ".id");
    const std::string role = r.String(node["role"], base + ".role");
    const std::optional<CameraRole> parsed_role = CameraRoleFromName(role);
    if (!parsed_role) r.Fail(base + ".role", "unknown role '" + role + "' (allowed: " + KnownCameraRoleNames() + ")");
    cam.role = *parsed_role;
    const std::string model_name = r.String(node["model"], base + ".model");
    const std::optional<CameraModel> model = CameraModelFromName(model_name);
    if (!model) {
      r.Fail(base + ".model", "unknown camera model '" + model_name + "' (allowed: " + KnownCameraModelNames() + ")");
    }
    cam.intrinsics = ReadIntrinsics(r, node, base, *model);
    const cv::Mat t = r.Matrix(node["T_world_cam"], base + ".T_world_cam");
    if (t.rows != 4 || t.cols != 4) r.Fail(base + ".T_world_cam", "expected a 4x4 matrix, got " + NodeReader::Size(t));
    Eigen::Matrix4d m;
    for (int row = 0; row < 4; ++row) {
      for (int col = 0; col < 4; ++col) m(row, col) = t.at<double>(row, col);
    }
    if (std::string why; !Rigid3d::FromMatrix4(m, &cam.T_world_cam, &why)) r.Fail(base + ".T_world_cam", why);
    if (!NodeReader::Absent(node["intrinsics_sigma"])) {
      cam.intrinsics_sigma = r.Vector(node["intrinsics_sigma"], base + ".intrinsics_sigma");
    }
    if (!NodeReader::Absent(node["pose_sigma"])) {
      const std::vector<double> s = r.Vector(node["pose_sigma"], base + ".pose_sigma");
      if (s.size() != 6)
        r.Fail(base + ".pose_sigma", "expected 6 values (rx ry rz rad, tx ty tz m), got " + std::to_string(s.size()));
      cam.pose_sigma = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(s.data());
    }
    if (!NodeReader::Absent(node["rms_px"])) cam.rms_px = r.Real(node["rms_px"], base + ".rms_px");
    if (!NodeReader::Absent(node["num_observations"])) {
      cam.num_observations = r.Int(node["num_observations"], base + ".num_observations");
    }
    out.cameras.push_back(std::move(cam));
  }
  if (!NodeReader::Absent(root["joint_covariance"])) {
    const cv::Mat c = r.Matrix(root["joint_covariance"], "joint_covariance");
    Eigen::MatrixXd m(c.rows, c.cols);
    for (int row = 0; row < c.rows; ++row)
      for (int col = 0; col < c.cols; ++col) m(row, col) = c.at<double>(row, col);
    out.joint_covariance = std::move(m);
  }
  if (auto p = CalibrationProblem(out)) r.Fail(p->field, p->problem);
  return out;
}

OpenCvCameraCalibration ParseSingle(const cv::FileStorage& fs, const std::string& file) {
  const NodeReader r(file);
  const cv::FileNode root = fs.root();
  if (!root.isMap()) r.Fail("", "the top level must be a map of nodes (camera_matrix, distortion_coefficients, ...)");
  OpenCvCameraCalibration out;
  CameraModel model = PinholeBrownConrady{};
  if (!NodeReader::Absent(root["fisheye_model"])) {
    const int fisheye = r.Int(root["fisheye_model"], "fisheye_model");
    if (fisheye != 0 && fisheye != 1) r.Fail("fisheye_model", "expected 0 or 1, got " + std::to_string(fisheye));
    if (fisheye == 1) model = KannalaBrandt{};
  }
  // OpenCV's sample names no model: 8, 12 or 14 coefficients with a non-zero k4, k5 or k6 are the rational one.
  if (std::holds_alternative<PinholeBrownConrady>(model) && !NodeReader::Absent(root["distortion_coefficients"])) {
    const std::vector<double> d = r.Vector(root["distortion_coefficients"], "distortion_coefficients");
    if ((d.size() == 8 || d.size() == 12 || d.size() == 14) && (d[5] != 0.0 || d[6] != 0.0 || d[7] != 0.0)) {
      model = PinholeRational{};
    }
  }
  out.intrinsics = ReadIntrinsics(r, root, "", model);
  if (!NodeReader::Absent(root["avg_reprojection_error"])) {
    out.avg_reprojection_error_px = r.Real(root["avg_reprojection_error"], "avg_reprojection_error");
  }
  if (!NodeReader::Absent(root["nframes"])) out.nframes = r.Int(root["nframes"], "nframes");
  if (!NodeReader::Absent(root["board_width"])) out.board_width = r.Int(root["board_width"], "board_width");
  if (!NodeReader::Absent(root["board_height"])) out.board_height = r.Int(root["board_height"], "board_height");
  if (!NodeReader::Absent(root["square_size"])) out.square_size = r.Real(root["square_size"], "square_size");
  if (!NodeReader::Absent(root["flags"])) out.flags = r.Int(root["flags"], "flags");
  if (!NodeReader::Absent(root["calibration_time"])) {
    out.calibration_time = r.String(root["calibration_time"], "calibration_time");
  }
  return out;
}

}  // namespace

const CalibratedCamera* MultiCameraCalibration::FindCamera(std::string_view id) const {
  for (const CalibratedCamera& c : cameras) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

void WriteCalibrationFile(const MultiCameraCalibration& calibration, const std::filesystem::path& path) {
  if (auto p = CalibrationProblem(calibration)) {
    throw InputError({path.string(), 0, p->field}, p->problem + " (not written)");
  }
  WriteFileStorage(path, [&calibration](cv::FileStorage& fs) {
    fs.writeComment("lightcap multi-camera calibration; format: docs/formats.md, \"Calibration file\".");
    fs.writeComment("T_world_cam maps camera coordinates (OpenCV frame) to world (Z up, floor z = 0, metres).");
    fs << "format" << std::string(kCalibrationFormat);
    fs << "num_cameras" << static_cast<int>(calibration.cameras.size());
    fs << "cameras"
       << "[";
    for (const CalibratedCamera& cam : calibration.cameras) {
      fs << "{";
      fs << "id" << cam.id;
      fs << "role" << std::string(CameraRoleName(cam.role));
      fs << "model" << std::string(CameraModelName(cam.intrinsics.model));
      fs << "image_width" << cam.intrinsics.width;
      fs << "image_height" << cam.intrinsics.height;
      fs << "camera_matrix" << CameraMatrix(cam.intrinsics);
      fs << "distortion_coefficients" << Distortion(cam.intrinsics, /*as_column=*/false);
      cv::Mat t(4, 4, CV_64F);
      const Eigen::Matrix4d m = cam.T_world_cam.ToMatrix4();
      for (int row = 0; row < 4; ++row) {
        for (int col = 0; col < 4; ++col) t.at<double>(row, col) = NoNegativeZero(m(row, col));
      }
      fs << "T_world_cam" << t;
      if (!cam.intrinsics_sigma.empty()) {
        fs << "intrinsics_sigma"
           << RowVector(cam.intrinsics_sigma.data(), static_cast<int>(cam.intrinsics_sigma.size()));
      }
      if (cam.pose_sigma) fs << "pose_sigma" << RowVector(cam.pose_sigma->data(), 6);
      if (cam.rms_px) fs << "rms_px" << NoNegativeZero(*cam.rms_px);
      if (cam.num_observations) fs << "num_observations" << *cam.num_observations;
      fs << "}";
    }
    fs << "]";
    if (calibration.joint_covariance) {
      const Eigen::MatrixXd& c = *calibration.joint_covariance;
      cv::Mat m(static_cast<int>(c.rows()), static_cast<int>(c.cols()), CV_64F);
      for (int row = 0; row < m.rows; ++row)
        for (int col = 0; col < m.cols; ++col) m.at<double>(row, col) = NoNegativeZero(c(row, col));
      fs << "joint_covariance" << m;
    }
  });
}

int MultiCameraCalibration::JointCovarianceOffset(std::size_t i) const {
  int offset = 0;
  for (std::size_t j = 0; j < i && j < cameras.size(); ++j)
    offset += 6 + static_cast<int>(cameras[j].intrinsics.params.size());
  return offset;
}

// Runs a parse of `file`; what OpenCV's FileNode accessors throw on a damaged file (a node read as a map that is
// not one, a string whose stored length is corrupt) becomes an InputError naming the file: bad input, not a bug.
template <typename Parse>
auto Guarded(const std::string& file, Parse parse) {
  try {
    return parse();
  } catch (const cv::Exception& e) {
    throw InputError({file, 0, ""}, "FileStorage could not read a node (damaged file?): " + e.err);
  } catch (const std::length_error&) {
    throw InputError({file, 0, ""}, "FileStorage could not read a node: a stored length is out of range (damaged file?)");
  }
}

MultiCameraCalibration ReadCalibrationFile(const std::filesystem::path& path) {
  return Guarded(path.string(), [&] { return ParseMulti(OpenFileStorageForReading(path), path.string()); });
}

void WriteOpenCvCalibrationFile(const OpenCvCameraCalibration& calibration, const std::filesystem::path& path) {
  if (auto p = IntrinsicsProblem(calibration.intrinsics, "")) {
    throw InputError({path.string(), 0, p->field}, p->problem + " (not written)");
  }
  std::string time_text = calibration.calibration_time;
  if (time_text.empty()) {
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    localtime_r(&now, &local);
    char buf[128];
    std::strftime(buf, sizeof(buf), "%c", &local);
    time_text = buf;
  }
  WriteFileStorage(path, [&](cv::FileStorage& fs) {
    const CameraIntrinsics& in = calibration.intrinsics;
    fs << "calibration_time" << time_text;
    if (calibration.nframes) fs << "nframes" << *calibration.nframes;
    fs << "image_width" << in.width;
    fs << "image_height" << in.height;
    if (calibration.board_width) fs << "board_width" << *calibration.board_width;
    if (calibration.board_height) fs << "board_height" << *calibration.board_height;
    if (calibration.square_size) fs << "square_size" << *calibration.square_size;
    fs << "flags" << calibration.flags;
    fs << "fisheye_model" << (std::holds_alternative<KannalaBrandt>(in.model) ? 1 : 0);
    fs << "camera_matrix" << CameraMatrix(in);
    fs << "distortion_coefficients" << Distortion(in, /*as_column=*/true);
    if (calibration.avg_reprojection_error_px) fs << "avg_reprojection_error" << *calibration.avg_reprojection_error_px;
  });
}

OpenCvCameraCalibration ReadOpenCvCalibrationFile(const std::filesystem::path& path) {
  return Guarded(path.string(), [&] { return ParseSingle(OpenFileStorageForReading(path), path.string()); });
}

namespace {

CameraIntrinsics ReadCameraIntrinsicsUnguarded(const std::filesystem::path& path, std::string_view camera_id) {
  const std::string file = path.string();
  const cv::FileStorage fs = OpenFileStorageForReading(path);
  const cv::FileNode root = fs.root();
  if (!root.isMap()) {
    throw InputError({file, 0, ""}, "the top level must be a map of nodes (a lightcap or OpenCV calibration file)");
  }
  if (!NodeReader::Absent(root["format"])) {
    const MultiCameraCalibration all = ParseMulti(fs, file);
    std::string ids;
    for (const CalibratedCamera& c : all.cameras) ids += (ids.empty() ? "" : ", ") + c.id;
    if (camera_id.empty()) {
      if (all.cameras.size() != 1) {
        throw InputError({file, 0, "cameras"}, "the file holds " + std::to_string(all.cameras.size()) +
                                                   " cameras; name one (ids: " + ids + ")");
      }
      return all.cameras[0].intrinsics;
    }
    const CalibratedCamera* cam = all.FindCamera(camera_id);
    if (cam == nullptr)
      throw InputError({file, 0, "cameras"}, "no camera '" + std::string(camera_id) + "' (ids: " + ids + ")");
    return cam->intrinsics;
  }
  if (!NodeReader::Absent(root["camera_matrix"])) return ParseSingle(fs, file).intrinsics;
  throw InputError({file, 0, ""},
                   "neither a lightcap calibration file (no 'format' node) nor an OpenCV camera file "
                   "(no 'camera_matrix' node)");
}

}  // namespace

CameraIntrinsics ReadCameraIntrinsics(const std::filesystem::path& path, std::string_view camera_id) {
  return Guarded(path.string(), [&] { return ReadCameraIntrinsicsUnguarded(path, camera_id); });
}

}  // namespace lightcap
