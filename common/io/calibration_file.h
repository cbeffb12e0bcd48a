// Calibration files in OpenCV FileStorage YAML: lightcap's multi-camera calibration.yaml and OpenCV's
// single-camera sample layout (docs/formats.md "Calibration file").
//
// Both are written with cv::FileStorage, so OpenCV reads them unchanged:
//   cv::FileStorage fs("calibration.yaml", cv::FileStorage::READ);
//   cv::Mat K, D;
//   fs["cameras"][0]["camera_matrix"] >> K;            // 3x3 CV_64F
//   fs["cameras"][0]["distortion_coefficients"] >> D;  // 1x5 (pinhole) or 1x4 (fisheye), OpenCV order
// Doubles are written with 17 significant digits and read back bit-identical (−0 is stored as +0: OpenCV's
// formatter drops the sign of zero). Readers accept what
// cv::FileStorage opens (YAML with its "%YAML:1.0" header, JSON, XML), check every node (sizes, finite values,
// model rules) and throw InputError naming the file and the node: "calibration.yaml: cameras[1].camera_matrix:
// expected a 3x3 matrix, got 3x1" (FileStorage reports no node lines; a syntax error carries its line).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/studio/studio.h"

namespace lightcap {

// The value of the `format` node of a multi-camera file this build reads and writes.
inline constexpr std::string_view kCalibrationFormat = "lightcap.calibration/1";

// One camera's calibration result.
struct CalibratedCamera {
  std::string id;  // as in studio.yaml; unique in the file, not empty
  CameraRole role = CameraRole::kWitness;
  // Complete: params has CameraModelNumParams(model) values in the model's order, fx, fy > 0 (pixels).
  CameraIntrinsics intrinsics;
  // Camera → world (DESIGN §3); satisfies the pose invariant of studio.h.
  Rigid3d T_world_cam;
  // Standard deviations of intrinsics.params, same order and units; empty = not estimated. Each ≥ 0.
  std::vector<double> intrinsics_sigma;
  // Standard deviations (ωx ωy ωz [rad], υx υy υz [m]) of the pose perturbation
  // R_world_cam = R̂·Exp(ω) (ω in the camera frame), t_world_cam = t̂ + υ (world frame). Each ≥ 0.
  std::optional<Eigen::Matrix<double, 6, 1>> pose_sigma;
  std::optional<double> rms_px;         // RMS reprojection error of this camera's observations, pixels, ≥ 0
  std::optional<int> num_observations;  // 2-D points used, ≥ 0
};

// The content of a calibration.yaml.
struct MultiCameraCalibration {
  std::vector<CalibratedCamera> cameras;
  // The joint covariance of every camera's parameters (cross terms between cameras and between a camera's pose and
  // intrinsics included): per camera in `cameras` order, its pose tangent (ωx ωy ωz υx υy υz, as pose_sigma) then
  // its intrinsics.params; n = Σ (6 + params) rows. Square, symmetric, finite, diagonal ≥ 0. Absent = σs only.
  std::optional<Eigen::MatrixXd> joint_covariance;
  // First row of camera i's block in joint_covariance: Σ_{j<i} (6 + cameras[j].intrinsics.params.size()).
  int JointCovarianceOffset(std::size_t i) const;

  const CalibratedCamera* FindCamera(std::string_view id) const;  // nullptr when absent
};

// Writes `calibration` (format lightcap.calibration/1) through a temporary file and a rename. InputError
// naming `path` and the node when a camera breaks a rule above ("cameras[2].intrinsics: ..."), or with the
// system's reason when the file cannot be written.
void WriteCalibrationFile(const MultiCameraCalibration& calibration, const std::filesystem::path& path);

// Reads and checks a multi-camera file. InputError on any problem (file, node, what is wrong). Unknown nodes
// are errors too (with the closest known name), as in studio.yaml.
MultiCameraCalibration ReadCalibrationFile(const std::filesystem::path& path);

// One camera in the layout of OpenCV's samples/cpp/calibration.cpp (and its calibration tutorial, which adds
// fisheye_model). Only the intrinsics are required.
struct OpenCvCameraCalibration {
  CameraIntrinsics intrinsics;                      // complete, as CalibratedCamera::intrinsics
  std::optional<double> avg_reprojection_error_px;  // "avg_reprojection_error"
  std::optional<int> nframes;                       // views used
  // The pattern the camera was calibrated with: board_width (inner corners or circles per row), board_height,
  // square_size (metres; OpenCV's own samples use whatever unit the user gave).
  std::optional<int> board_width;
  std::optional<int> board_height;
  std::optional<double> square_size;
  int flags = 0;                 // OpenCV calibration flags, as the sample writes them
  std::string calibration_time;  // free text; written as the local time when empty
};

// Writes the OpenCV sample layout (distortion_coefficients N x 1 like the sample; fisheye_model 1 for
// kannala_brandt, 0 otherwise). InputError as WriteCalibrationFile.
void WriteOpenCvCalibrationFile(const OpenCvCameraCalibration& calibration, const std::filesystem::path& path);

// Reads the OpenCV sample layout: image_width, image_height, camera_matrix and distortion_coefficients are
// required; fisheye_model 1 selects kannala_brandt (absent or 0: pinhole_brown_conrady); the optional nodes
// above are read when present and every other node is ignored (OpenCV writes many).
OpenCvCameraCalibration ReadOpenCvCalibrationFile(const std::filesystem::path& path);

// The intrinsics of one camera from either layout: from a multi-camera file the camera `camera_id` (may be
// empty when the file holds exactly one camera); from an OpenCV single-camera file its camera (camera_id is
// then not checked). InputError when the camera is not there or the file is neither layout.
CameraIntrinsics ReadCameraIntrinsics(const std::filesystem::path& path, std::string_view camera_id = {});

}  // namespace lightcap
