// What Blender 3.4 makes of lightcap's light exports, measured (docs/exports.md "Blender"): the glTF importer's
// unit and cone conversions, Cycles' spot fall-off and IES scale, and the radiance a Lambertian floor renders to.
//
//   const BlenderSpot s = BlenderSpotFromGltf(light.cone.inner_rad, light.cone.outer_rad);
//   const double I = light.intensity * BlenderSpotAttenuation(phi, s);   // what Cycles sends along φ
#pragma once

#include <numbers>

namespace lightcap::render_check {

// Blender's lumens per watt: io_scene_gltf2's PBR_WATTS_TO_LUMENS; Cycles' W/sr × 683 = cd (measured: a 1000 cd
// glTF spot renders a floor 2.5 m below it at 1000.0 cd·ρ/(π·683·d²)).
inline constexpr double kBlenderLumensPerWatt = 683.0;

// The power Blender 3.4's glTF importer gives a point or spot light of `candela` (lighting mode "Standard", the
// default): P = I·4π/683 W. Cycles sends P/(4π) W/sr on the axis, i.e. I·(1/683) W/sr = I cd.
inline double BlenderWattsFromCandela(double candela) {
  return candela * 4.0 * std::numbers::pi / kBlenderLumensPerWatt;
}

// Blender's spot cone: spot_size (full angle, radians) and spot_blend in [0, 1].
struct BlenderSpot {
  double spot_size_rad = 0.0;
  double blend = 0.0;
};

// The importer's mapping of KHR_lights_punctual's cone: spot_size = 2·outer, spot_blend = 1 − inner/outer.
BlenderSpot BlenderSpotFromGltf(double inner_rad, double outer_rad);

// Cycles 3.4's spot attenuation at φ off the axis, measured on a floor render (docs/exports.md): with c = cos φ,
// c0 = cos(spot_size/2), t = (c − c0)/((1 − c0)·blend):  a(φ) = c·smoothstep(clamp(t, 0, 1)) for c > c0, else 0
// (smoothstep(x) = 3x² − 2x³; t = 1 when blend = 0). Note the factor cos φ, and a smoothstep in cos φ where
// KHR_lights_punctual's reference squares a linear ramp between the inner and the outer cone.
double BlenderSpotAttenuation(double phi_rad, const BlenderSpot& spot);

// The illuminance on a Lambertian surface of albedo ρ from its rendered radiance L (Blender's W/(m²·sr), linear
// EXR): E = π·L/ρ W/m², × 683: lux for candela intensities (relative units for relative ones).
inline double IlluminanceFromRadiance(double radiance, double albedo) {
  return std::numbers::pi * radiance * kBlenderLumensPerWatt / albedo;
}

}  // namespace lightcap::render_check
