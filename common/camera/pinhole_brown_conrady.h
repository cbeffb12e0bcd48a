// Pinhole camera with Brown–Conrady distortion, parameters and maths identical to OpenCV's calib3d.
#pragma once

namespace lightcap {

// Parameter order (OpenCV): fx fy cx cy k1 k2 p1 p2 k3.
struct PinholeBrownConrady {
  static constexpr const char* kName = "pinhole_brown_conrady";
  static constexpr int kNumParams = 9;
  static constexpr int kNumDistortion = 5;
};

}  // namespace lightcap
