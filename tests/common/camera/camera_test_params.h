// Realistic camera parameters shared by the camera tests: a witness camera, the fisheye probe, OpenCV's sample.
#pragma once

#include <array>

namespace lightcap::testing {

// 1920×1080 witness camera, pinhole + Brown–Conrady (fx fy cx cy k1 k2 p1 p2 k3): a ~70° horizontal FOV lens
// with the barrel distortion typical of a C-mount zoom.
inline constexpr int kWitnessWidth = 1920;
inline constexpr int kWitnessHeight = 1080;
inline constexpr std::array<double, 9> kWitnessParams = {1400.0, 1398.5, 962.3,   538.7, -0.28,
                                                         0.1,    1e-4,   -1.2e-4, -0.02};

// 6000×4000 DSLR with a ~190° fisheye (the light probe), Kannala–Brandt (fx fy cx cy k1 k2 k3 k4): close to
// equidistant, f ≈ 1700 px; the image circle is cropped top and bottom, the corners see ~119° off-axis.
inline constexpr int kProbeWidth = 6000;
inline constexpr int kProbeHeight = 4000;
inline constexpr std::array<double, 8> kProbeParams = {1700.0, 1700.4, 3001.2, 1998.7, 0.02, -0.005, 0.0008, -0.0001};

// OpenCV's fisheye reference lens of the ROS set (shared data ros_fisheye_mono_800x503, ost.yaml from
// ros-perception/image_pipeline PR 439, written by cv::fisheye::calibrate; BSD): 800×503,
// K = [290.050152 0 399.938345; 0 289.392837 273.885669], D = (-0.030464, -0.019695, 0.002098, 0.001030).
inline constexpr int kRosFisheyeWidth = 800;
inline constexpr int kRosFisheyeHeight = 503;
inline constexpr std::array<double, 8> kRosFisheyeParams = {290.050152, 289.392837, 399.938345, 273.885669,
                                                            -0.030464,  -0.019695,  0.002098,   0.001030};

// A 1920×1080 wide-angle witness with OpenCV's rational model (fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6): cam_0 of
// OpenCV's 3cams-one-line set as `lightcap calibrate` fits it (shared data opencv_multiview_acircles); numerator
// and denominator large and nearly cancelling (net k1 ≈ −0.40), as OpenCV's CALIB_RATIONAL_MODEL fits are.
inline constexpr std::array<double, 12> kRationalParams = {
    1141.5927861955456, 1133.5742039888255, 946.35670752300769, 542.71617591406186,
    3.7306133762539053, 1.3271256205263615, 1.2618101492889992e-04, 1.1365401771707369e-04,
    2.8137247176673551e-02, 4.1334365431966820, 2.7203523804453975, 0.27504779792733564};

}  // namespace lightcap::testing
