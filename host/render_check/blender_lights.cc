// Blender 3.4's light conventions (host/render_check/blender_lights.h).
#include "host/render_check/blender_lights.h"

#include <algorithm>
#include <cmath>

namespace lightcap::render_check {

BlenderSpot BlenderSpotFromGltf(double inner_rad, double outer_rad) {
  BlenderSpot s;
  s.spot_size_rad = 2.0 * outer_rad;
  s.blend = outer_rad > 0.0 ? 1.0 - inner_rad / outer_rad : 1.0;
  return s;
}

double BlenderSpotAttenuation(double phi_rad, const BlenderSpot& spot) {
  const double c = std::cos(phi_rad);
  const double c0 = std::cos(spot.spot_size_rad / 2.0);
  if (!(c > c0)) return 0.0;
  const double smooth = (1.0 - c0) * spot.blend;
  const double t = smooth > 0.0 ? std::clamp((c - c0) / smooth, 0.0, 1.0) : 1.0;
  return c * t * t * (3.0 - 2.0 * t);
}

}  // namespace lightcap::render_check
