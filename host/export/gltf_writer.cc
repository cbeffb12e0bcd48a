// glTF 2.0 writer (docs/exports.md "glTF"), through tinygltf.
#include "host/export/gltf_writer.h"

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "common/io/text_file.h"
#include "host/export/export_frames.h"

namespace lightcap::exporter {
namespace {

using tinygltf::Value;
constexpr double kDeg = std::numbers::pi / 180.0;

Value Vec(const Eigen::Vector3d& v) { return Value(Value::Array{Value(v.x()), Value(v.y()), Value(v.z())}); }

Value Numbers(const std::vector<double>& v) {
  Value::Array a;
  for (const double x : v) a.push_back(Value(x));
  return Value(a);
}

std::vector<double> Translation(const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d p = GltfFromWorld() * p_world;
  return {p.x(), p.y(), p.z()};
}

std::vector<double> Rotation(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }

Eigen::Quaterniond CameraNodeRotation(const Rigid3d& T_world_cam) {
  const Eigen::Matrix3d R = GltfFromWorld() * GraphicsCameraRotation(T_world_cam.rotation.toRotationMatrix());
  return Eigen::Quaterniond(R).normalized();
}

tinygltf::Value LightExtras(const ExportLight& l, bool photometric) {
  Value::Object o;
  o["id"] = Value(l.id);
  o["k1"] = Value(l.k1);
  o["k1_sigma"] = Value(l.k1_sigma);
  o["k2"] = Value(l.k2);
  o["k2_sigma"] = Value(l.k2_sigma);
  o["cutoff_half_angle_deg"] = Value(l.cutoff_rad / kDeg);
  o["beam_angle_deg"] = Value(l.beam_angle_deg);
  o["beam_angle_sigma_deg"] = Value(l.beam_angle_sigma_deg);
  o["position_m"] = Vec(l.position_m);  // lightcap's world frame (z up)
  o["position_sigma_m"] = Vec(l.position_sigma_m);
  o["direction"] = Vec(l.direction);
  o["direction_sigma_deg"] = Value(l.direction_sigma_deg);
  o["intensity_units"] = Value(std::string(photometric ? "candela" : "relative"));
  o["intensity_sigma"] = Value(l.intensity_sigma);
  o["inner_cone_deg"] = Value(l.cone.inner_rad / kDeg);
  o["outer_cone_deg"] = Value(l.cone.outer_rad / kDeg);
  o["cone_fit_rms"] = Value(l.cone.rms);
  o["num_probes"] = Value(l.num_probes);
  return Value(Value::Object{{"lightcap", Value(o)}});
}

}  // namespace

std::string GltfText(const ExportScene& scene) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "lightcap " LIGHTCAP_VERSION;
  model.extensionsUsed.push_back("KHR_lights_punctual");
  const auto add_node = [&model](tinygltf::Node node) {
    model.nodes.push_back(std::move(node));
    return static_cast<int>(model.nodes.size() - 1);
  };
  tinygltf::Node root, lights_group, cameras_group, probes_group;
  root.name = "lightcap";
  root.extras = Value(Value::Object{{"lightcap", Value(Value::Object{{"session", Value(scene.session_name)},
                                                                     {"frame", Value(std::string("world z up, metres: "
                                                                                                 "p_gltf = (x, z, -y)"))}})}});
  lights_group.name = "lights";
  cameras_group.name = "cameras";
  probes_group.name = "probes";

  for (const ExportLight& l : scene.lights) {
    CheckFinite(l);
    tinygltf::Light light;
    light.name = l.id;
    light.type = "spot";
    light.color = {1.0, 1.0, 1.0};
    light.intensity = l.intensity;
    light.spot.innerConeAngle = l.cone.inner_rad;
    light.spot.outerConeAngle = l.cone.outer_rad;
    model.lights.push_back(light);
    tinygltf::Node node;
    node.name = l.id;
    node.translation = Translation(l.position_m);
    node.rotation = Rotation(LightRotation(GltfFromWorld() * l.direction));
    node.extensions["KHR_lights_punctual"] =
        Value(Value::Object{{"light", Value(static_cast<int>(model.lights.size() - 1))}});
    node.extras = LightExtras(l, scene.photometric);
    lights_group.children.push_back(add_node(node));
  }
  for (const ExportCamera& c : scene.cameras) {
    const double* p = c.intrinsics.params.data();  // fx fy cx cy ...
    const double w = c.intrinsics.width, h = c.intrinsics.height;
    tinygltf::Camera camera;
    camera.name = c.id;
    camera.type = "perspective";
    camera.perspective.yfov = 2.0 * std::atan(h / (2.0 * p[1]));
    camera.perspective.aspectRatio = (w * p[1]) / (h * p[0]);
    camera.perspective.znear = 0.05;
    camera.perspective.zfar = 1000.0;  // tinygltf always writes zfar (an absent one means infinite)
    model.cameras.push_back(camera);
    tinygltf::Node node;
    node.name = c.id;
    node.camera = static_cast<int>(model.cameras.size() - 1);
    node.translation = Translation(c.T_world_cam.translation);
    node.rotation = Rotation(CameraNodeRotation(c.T_world_cam));
    Value::Object o{{"role", Value(c.role)},     {"width", Value(c.intrinsics.width)},
                    {"height", Value(c.intrinsics.height)}, {"model", Value(std::string("pinhole_brown_conrady"))},
                    {"params", Numbers(c.intrinsics.params)}};
    node.extras = Value(Value::Object{{"lightcap", Value(o)}});
    cameras_group.children.push_back(add_node(node));
  }
  for (const ExportProbe& probe : scene.probes) {
    tinygltf::Node node;
    char name[32];
    std::snprintf(name, sizeof name, "probe_%04d", probe.probe_index);
    node.name = name;
    node.translation = Translation(probe.T_world_cam.translation);
    node.rotation = Rotation(CameraNodeRotation(probe.T_world_cam));
    probes_group.children.push_back(add_node(node));
  }
  for (tinygltf::Node* group : {&lights_group, &cameras_group, &probes_group})
    if (!group->children.empty()) root.children.push_back(add_node(*group));
  const int root_index = add_node(root);
  tinygltf::Scene s;
  s.name = scene.session_name;
  s.nodes.push_back(root_index);
  model.scenes.push_back(s);
  model.defaultScene = 0;

  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/true, /*writeBinary=*/false))
    throw std::runtime_error("tinygltf could not serialise the glTF model");
  return out.str();
}

void WriteGltf(const ExportScene& scene, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, GltfText(scene));
}

}  // namespace lightcap::exporter
