// Synthetic marker frames drawn in code (no simulator): coloured discs with known centres on a textured grey
// background, shared by the edge detector tests (native and under qemu) and bench/edge.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/studio/studio.h"

namespace lightcap::edge::testing {

// The default scenario's four colour classes (sim/scenarios/default.yaml): red 340–20°, yellow 40–70°,
// green 100–150°, blue 200–250°, saturation ≥ 0.5, value ≥ 0.25.
std::vector<MarkerColorClass> DefaultColorClasses();

// A disc (or ellipse, axis_ratio < 1, major axis along `angle_rad`) of one encoded colour R'G'B' (0–255).
struct SyntheticDisc {
  double x = 0.0, y = 0.0;  // centre, pixels (origin at the centre of the top-left pixel)
  double radius_px = 6.0;   // semi-major axis
  double axis_ratio = 1.0;
  double angle_rad = 0.0;
  double rgb[3] = {230, 40, 30};
};

// A colour inside class k of DefaultColorClasses(): its hue centre, saturation 0.85, value 0.85 (encoded).
void ClassColour(int k, double rgb[3]);

// A tightly packed BGR image (3·width·height bytes) of a smooth grey background (level ≈ 110 DN with a gradient
// and a low-frequency texture, seeded) with the discs painted over it. Edge pixels mix disc and background in
// proportion to the disc's coverage, sampled on a 16 × 16 grid per pixel (linear in the encoded values, so a
// 2 × 2 block's chroma is linear in its coverage). The exact area centroid of each disc is its centre to
// ≤ 1e-3 px (the sampling grid is symmetric).
std::vector<uint8_t> DrawDiscs(int width, int height, const std::vector<SyntheticDisc>& discs, uint64_t seed);

// Black filled circles of an asymmetric circle grid (rows × cols, spacing `spacing_px`, diameter
// `diameter_px`) on a white board over the grey background, as in DrawDiscs: grey only, no marker colour.
std::vector<uint8_t> DrawCircleGrid(int width, int height, int rows, int cols, double spacing_px,
                                    double diameter_px, double x0, double y0, uint64_t seed);

}  // namespace lightcap::edge::testing
