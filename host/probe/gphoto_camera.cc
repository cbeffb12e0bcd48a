// The probe DSLR through libgphoto2: the only file that includes gphoto2's headers (host/probe/gphoto_camera.h).
#include "host/probe/gphoto_camera.h"

#include <gphoto2/gphoto2.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>
#include <utility>

#include "common/base/error.h"

namespace lightcap::probe {
namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string ResultText(int rc) { return std::string(gp_result_as_string(rc)) + " (" + std::to_string(rc) + ")"; }

// One line: "call (model on port): libgphoto2's text (code)" and a hint for the failures users meet on set.
[[noreturn]] void Fail(const char* call, const std::string& where, int rc) {
  std::string hint;
  if (rc == GP_ERROR_IO_USB_CLAIM)
    hint = "; another program holds the camera (a desktop's gvfs-gphoto2-volume-monitor, or a second lightcap)";
  else if (rc == GP_ERROR_CAMERA_BUSY)
    hint = "; the body is busy (card writing, a menu open, or autofocus that cannot lock: set the lens to MF)";
  const CameraError::Kind kind =
      (rc == GP_ERROR_IO_USB_FIND || rc == GP_ERROR_MODEL_NOT_FOUND)
          ? CameraError::Kind::kNoCamera
          : (rc == GP_ERROR_NOT_SUPPORTED ? CameraError::Kind::kUnsupported : CameraError::Kind::kLibrary);
  throw CameraError(kind, std::string(call) + " (" + where + "): " + ResultText(rc) + hint);
}

void Check(int rc, const char* call, const std::string& where) {
  if (rc < GP_OK) Fail(call, where, rc);
}

// Owning wrappers of the C objects: released on every path out.
struct ListDeleter {
  void operator()(CameraList* l) const { gp_list_free(l); }
};
using ListPtr = std::unique_ptr<CameraList, ListDeleter>;
ListPtr NewList(const std::string& where) {
  CameraList* l = nullptr;
  Check(gp_list_new(&l), "gp_list_new", where);
  return ListPtr(l);
}
struct WidgetDeleter {
  void operator()(CameraWidget* w) const { gp_widget_free(w); }
};
using WidgetPtr = std::unique_ptr<CameraWidget, WidgetDeleter>;
struct ContextDeleter {
  void operator()(GPContext* c) const { gp_context_unref(c); }
};
using ContextPtr = std::unique_ptr<GPContext, ContextDeleter>;
struct AbilitiesDeleter {
  void operator()(CameraAbilitiesList* a) const { gp_abilities_list_free(a); }
};
struct PortsDeleter {
  void operator()(GPPortInfoList* p) const { gp_port_info_list_free(p); }
};

CameraSetting::Type TypeOf(CameraWidgetType t) {
  switch (t) {
    case GP_WIDGET_WINDOW:
      return CameraSetting::Type::kWindow;
    case GP_WIDGET_SECTION:
      return CameraSetting::Type::kSection;
    case GP_WIDGET_TEXT:
      return CameraSetting::Type::kText;
    case GP_WIDGET_RANGE:
      return CameraSetting::Type::kRange;
    case GP_WIDGET_TOGGLE:
      return CameraSetting::Type::kToggle;
    case GP_WIDGET_RADIO:
      return CameraSetting::Type::kRadio;
    case GP_WIDGET_MENU:
      return CameraSetting::Type::kMenu;
    case GP_WIDGET_BUTTON:
      return CameraSetting::Type::kButton;
    case GP_WIDGET_DATE:
      return CameraSetting::Type::kDate;
  }
  return CameraSetting::Type::kText;
}

std::string NumberText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The widget's value as text (see CameraSetting::value).
std::string ValueText(CameraWidget* w, CameraWidgetType type) {
  switch (type) {
    case GP_WIDGET_TEXT:
    case GP_WIDGET_RADIO:
    case GP_WIDGET_MENU: {
      const char* v = nullptr;
      if (gp_widget_get_value(w, &v) < GP_OK || !v) return "";
      return v;
    }
    case GP_WIDGET_RANGE: {
      float v = 0;
      if (gp_widget_get_value(w, &v) < GP_OK) return "";
      return NumberText(v);
    }
    case GP_WIDGET_TOGGLE:
    case GP_WIDGET_DATE: {
      int v = 0;
      if (gp_widget_get_value(w, &v) < GP_OK) return "";
      return std::to_string(v);
    }
    default:
      return "";
  }
}

CameraSetting Describe(CameraWidget* w, const std::string& parent_path) {
  CameraSetting s;
  const char* name = nullptr;
  const char* label = nullptr;
  CameraWidgetType type = GP_WIDGET_TEXT;
  gp_widget_get_name(w, &name);
  gp_widget_get_label(w, &label);
  gp_widget_get_type(w, &type);
  s.name = name ? name : "";
  s.label = label ? label : "";
  s.path = parent_path + "/" + s.name;
  s.type = TypeOf(type);
  s.value = ValueText(w, type);
  int ro = 0;
  gp_widget_get_readonly(w, &ro);
  s.read_only = ro != 0;
  if (type == GP_WIDGET_RADIO || type == GP_WIDGET_MENU) {
    const int n = gp_widget_count_choices(w);
    for (int i = 0; i < n; ++i) {
      const char* c = nullptr;
      if (gp_widget_get_choice(w, i, &c) >= GP_OK && c) s.choices.emplace_back(c);
    }
  } else if (type == GP_WIDGET_RANGE) {
    float lo = 0, hi = 0, step = 0;
    gp_widget_get_range(w, &lo, &hi, &step);
    s.range_min = lo;
    s.range_max = hi;
    s.range_step = step;
  }
  return s;
}

void Walk(CameraWidget* w, const std::string& parent_path, std::vector<CameraSetting>* out) {
  out->push_back(Describe(w, parent_path));
  const std::string path = out->back().path;
  const int n = gp_widget_count_children(w);
  for (int i = 0; i < n; ++i) {
    CameraWidget* child = nullptr;
    if (gp_widget_get_child(w, i, &child) >= GP_OK && child) Walk(child, path == "/" ? "" : path, out);
  }
}

struct Candidates {
  std::vector<std::string_view> names;
  std::vector<std::string_view> labels;
};
Candidates CandidatesOf(ExposureSetting s) {
  switch (s) {
    case ExposureSetting::kShutterSpeed:
      return {{"shutterspeed", "shutterspeed2", "exposuretime"}, {"Shutter Speed"}};
    case ExposureSetting::kAperture:
      return {{"aperture", "f-number", "fnumber"}, {"Aperture", "F-Number"}};
    case ExposureSetting::kIso:
      return {{"iso", "isospeed", "exposureindex"}, {"ISO Speed", "ISO"}};
  }
  return {};
}

// Parses a whole decimal number ("30", "0.5", "3.2"); false on anything else.
bool ParseDecimal(std::string_view s, double* v) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(*v);
}

}  // namespace

std::string_view SettingTypeName(CameraSetting::Type type) {
  switch (type) {
    case CameraSetting::Type::kWindow:
      return "window";
    case CameraSetting::Type::kSection:
      return "section";
    case CameraSetting::Type::kText:
      return "text";
    case CameraSetting::Type::kRange:
      return "range";
    case CameraSetting::Type::kToggle:
      return "toggle";
    case CameraSetting::Type::kRadio:
      return "radio";
    case CameraSetting::Type::kMenu:
      return "menu";
    case CameraSetting::Type::kButton:
      return "button";
    case CameraSetting::Type::kDate:
      return "date";
  }
  return "?";
}

std::string_view ExposureSettingName(ExposureSetting setting) {
  switch (setting) {
    case ExposureSetting::kShutterSpeed:
      return "shutter speed";
    case ExposureSetting::kAperture:
      return "aperture";
    case ExposureSetting::kIso:
      return "ISO";
  }
  return "?";
}

std::string ExposureSettingCandidates(ExposureSetting setting) {
  const Candidates c = CandidatesOf(setting);
  std::string out;
  for (std::string_view n : c.names) out += (out.empty() ? "" : ", ") + std::string(n);
  for (std::string_view l : c.labels) out += ", label '" + std::string(l) + "'";
  return out;
}

std::optional<double> ParseShutterSpeed(std::string_view text, std::string* why) {
  const auto refuse = [&](const std::string& reason) -> std::optional<double> {
    if (why) *why = reason;
    return std::nullopt;
  };
  std::string s;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) s += c;
  const std::string lower = Lower(s);
  if (lower.empty()) return refuse("empty shutter speed");
  if (lower == "bulb" || lower == "time" || lower == "auto" || lower == "x" || lower.rfind("x1/", 0) == 0)
    return refuse("'" + std::string(text) +
                  "' is not a fixed exposure time (bulb, time, auto and flash sync are refused: a bracket needs "
                  "timed exposures)");
  std::string_view body = lower;
  if (!body.empty() && (body.back() == 's' || body.back() == '"')) body.remove_suffix(1);
  double seconds = 0;
  const std::size_t slash = body.find('/');
  if (slash != std::string_view::npos) {
    double num = 0, den = 0;
    if (!ParseDecimal(body.substr(0, slash), &num) || !ParseDecimal(body.substr(slash + 1), &den) || den <= 0)
      return refuse("'" + std::string(text) + "' is not a shutter speed (expected 1/8000, 0.5, 30 or 30s)");
    seconds = num / den;
  } else if (!ParseDecimal(body, &seconds)) {
    return refuse("'" + std::string(text) + "' is not a shutter speed (expected 1/8000, 0.5, 30 or 30s)");
  }
  if (!(seconds > 0) || !std::isfinite(seconds))
    return refuse("'" + std::string(text) + "': a shutter speed must be > 0 s");
  return seconds;
}

std::vector<DetectedCamera> DetectCameras() {
  const ContextPtr context(gp_context_new());
  const std::string where = "camera detection";
  ListPtr list = NewList(where);
  const int rc = gp_camera_autodetect(list.get(), context.get());
  if (rc == GP_ERROR_LIBRARY) {
    const char* iolibs = std::getenv("IOLIBS");
    throw CameraError(CameraError::Kind::kNoCamera,
                      std::string("no camera found: libgphoto2 loaded no port library (") +
                          (iolibs ? "IOLIBS=" + std::string(iolibs) : std::string("its default folder")) +
                          "; install libgphoto2-port12, or unset IOLIBS)");
  }
  Check(rc, "gp_camera_autodetect", where);
  std::vector<DetectedCamera> out;
  const int n = gp_list_count(list.get());
  for (int i = 0; i < n; ++i) {
    const char* model = nullptr;
    const char* port = nullptr;
    gp_list_get_name(list.get(), i, &model);
    gp_list_get_value(list.get(), i, &port);
    out.push_back({model ? model : "", port ? port : ""});
  }
  return out;
}

struct GphotoCamera::Impl {
  ContextPtr context;
  Camera* camera = nullptr;
  std::string model, port;
  CameraAbilities abilities{};
  bool initialised = false;
  std::optional<std::optional<CameraSetting>> shutter;  // SetShutterSpeed's lookup, once

  std::string Where() const { return model + " on " + port; }
  ~Impl() {
    if (camera) {
      if (initialised) gp_camera_exit(camera, context.get());
      gp_camera_unref(camera);
    }
  }
};

namespace {

std::string DetectedList(const std::vector<DetectedCamera>& cams) {
  std::string out;
  for (const DetectedCamera& c : cams) out += (out.empty() ? "" : "; ") + c.model + " on " + c.port;
  return out;
}

constexpr const char* kNoCameraLine =
    "no camera found by libgphoto2 (gphoto2 --auto-detect lists none); connect the probe DSLR by USB and switch it "
    "on";

}  // namespace

GphotoCamera GphotoCamera::Open(const CameraSelector& selector) {
  std::string model = selector.model;
  std::string port = selector.port;
  if (model.empty() || port.empty()) {
    const std::vector<DetectedCamera> cams = DetectCameras();
    if (cams.empty())
      throw CameraError(CameraError::Kind::kNoCamera, std::string(kNoCameraLine) +
                                                          (model.empty() ? "" : " (looked for model '" + model + "')") +
                                                          (port.empty() ? "" : " (looked at port '" + port + "')"));
    const auto it = std::find_if(cams.begin(), cams.end(), [&](const DetectedCamera& c) {
      return (model.empty() || c.model == model) && (port.empty() || c.port == port);
    });
    if (it == cams.end())
      throw CameraError(CameraError::Kind::kNoCamera,
                        "no camera " + (model.empty() ? std::string() : "'" + model + "' ") +
                            (port.empty() ? std::string() : "at port '" + port + "' ") +
                            "found by libgphoto2 (it detects: " + DetectedList(cams) + ")");
    model = it->model;
    port = it->port;
  }

  auto impl = std::make_unique<Impl>();
  impl->context.reset(gp_context_new());
  impl->model = model;
  impl->port = port;
  const std::string where = impl->Where();

  CameraAbilitiesList* abilities_raw = nullptr;
  Check(gp_abilities_list_new(&abilities_raw), "gp_abilities_list_new", where);
  const std::unique_ptr<CameraAbilitiesList, AbilitiesDeleter> abilities(abilities_raw);
  Check(gp_abilities_list_load(abilities.get(), impl->context.get()), "gp_abilities_list_load", where);
  const int model_index = gp_abilities_list_lookup_model(abilities.get(), model.c_str());
  if (model_index < GP_OK)
    throw CameraError(CameraError::Kind::kNoCamera,
                      "libgphoto2 knows no camera model '" + model +
                          "' (gphoto2 --list-cameras lists the names; --camera takes the name exactly)");
  Check(gp_abilities_list_get_abilities(abilities.get(), model_index, &impl->abilities),
        "gp_abilities_list_get_abilities", where);

  GPPortInfoList* ports_raw = nullptr;
  Check(gp_port_info_list_new(&ports_raw), "gp_port_info_list_new", where);
  const std::unique_ptr<GPPortInfoList, PortsDeleter> ports(ports_raw);
  Check(gp_port_info_list_load(ports.get()), "gp_port_info_list_load", where);
  const int port_index = gp_port_info_list_lookup_path(ports.get(), port.c_str());
  if (port_index < GP_OK)
    throw CameraError(CameraError::Kind::kNoCamera, "libgphoto2 has no port '" + port + "' (" + ResultText(port_index) +
                                                        "; ports look like usb:001,004 or disk:/folder)");
  GPPortInfo port_info;
  Check(gp_port_info_list_get_info(ports.get(), port_index, &port_info), "gp_port_info_list_get_info", where);

  Check(gp_camera_new(&impl->camera), "gp_camera_new", where);
  Check(gp_camera_set_abilities(impl->camera, impl->abilities), "gp_camera_set_abilities", where);
  Check(gp_camera_set_port_info(impl->camera, port_info), "gp_camera_set_port_info", where);
  Check(gp_camera_init(impl->camera, impl->context.get()), "gp_camera_init", where);
  impl->initialised = true;
  return GphotoCamera(std::move(impl));
}

GphotoCamera::GphotoCamera(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GphotoCamera::GphotoCamera(GphotoCamera&&) noexcept = default;
GphotoCamera& GphotoCamera::operator=(GphotoCamera&&) noexcept = default;
GphotoCamera::~GphotoCamera() = default;

const std::string& GphotoCamera::model() const { return impl_->model; }
const std::string& GphotoCamera::port() const { return impl_->port; }
bool GphotoCamera::CanCapture() const { return (impl_->abilities.operations & GP_OPERATION_CAPTURE_IMAGE) != 0; }
bool GphotoCamera::CanConfigure() const { return (impl_->abilities.operations & GP_OPERATION_CONFIG) != 0; }
bool GphotoCamera::CanDelete() const { return (impl_->abilities.file_operations & GP_FILE_OPERATION_DELETE) != 0; }

std::vector<CameraSetting> GphotoCamera::ListConfig() {
  CameraWidget* root = nullptr;
  const int rc = gp_camera_get_config(impl_->camera, &root, impl_->context.get());
  if (rc == GP_ERROR_NOT_SUPPORTED) return {};
  Check(rc, "gp_camera_get_config", impl_->Where());
  const WidgetPtr owner(root);
  std::vector<CameraSetting> out;
  Walk(root, "", &out);
  return out;
}

std::optional<CameraSetting> GphotoCamera::FindSetting(ExposureSetting setting) {
  const std::vector<CameraSetting> all = ListConfig();
  const Candidates c = CandidatesOf(setting);
  const auto is_value = [](const CameraSetting& s) {
    return s.type != CameraSetting::Type::kWindow && s.type != CameraSetting::Type::kSection;
  };
  for (std::string_view name : c.names)
    for (const CameraSetting& s : all)
      if (is_value(s) && s.name == name) return s;
  for (std::string_view label : c.labels)
    for (const CameraSetting& s : all)
      if (is_value(s) && Lower(s.label) == Lower(label)) return s;
  return std::nullopt;
}

std::string GphotoCamera::SetSetting(const std::string& name, const std::string& value) {
  const std::string where = impl_->Where();
  // One widget, not the whole tree (a tree read takes up to a second on some bodies; a bracket sets many times).
  CameraWidget* w = nullptr;
  const int found = gp_camera_get_single_config(impl_->camera, name.c_str(), &w, impl_->context.get());
  if (found == GP_ERROR_BAD_PARAMETERS || found == GP_ERROR_NOT_SUPPORTED || (found >= GP_OK && !w))
    throw CameraError(CameraError::Kind::kUnsupported, where + ": no setting '" + name + "'");
  Check(found, "gp_camera_get_single_config", where + ", " + name);
  const WidgetPtr owner(w);
  const CameraSetting s = Describe(w, "");
  if (s.read_only) throw CameraError(CameraError::Kind::kUnsupported, where + ": setting '" + name + "' is read-only");
  int rc = GP_OK;
  switch (s.type) {
    case CameraSetting::Type::kRadio:
    case CameraSetting::Type::kMenu: {
      if (std::find(s.choices.begin(), s.choices.end(), value) == s.choices.end()) {
        std::string list;
        for (const std::string& ch : s.choices) list += (list.empty() ? "" : ", ") + ch;
        throw CameraError(CameraError::Kind::kUnsupported,
                          where + ": setting '" + name + "' has no choice '" + value + "' (choices: " + list + ")");
      }
      rc = gp_widget_set_value(w, value.c_str());
      break;
    }
    case CameraSetting::Type::kText:
      rc = gp_widget_set_value(w, value.c_str());
      break;
    case CameraSetting::Type::kRange: {
      double v = 0;
      if (!ParseDecimal(value, &v) || v < s.range_min || v > s.range_max)
        throw CameraError(CameraError::Kind::kUnsupported, where + ": setting '" + name + "' takes a number in [" +
                                                               NumberText(s.range_min) + ", " +
                                                               NumberText(s.range_max) + "], not '" + value + "'");
      const float f = static_cast<float>(v);
      rc = gp_widget_set_value(w, &f);
      break;
    }
    case CameraSetting::Type::kToggle: {
      if (value != "0" && value != "1")
        throw CameraError(CameraError::Kind::kUnsupported,
                          where + ": setting '" + name + "' is a toggle (0 or 1), not '" + value + "'");
      const int v = value == "1";
      rc = gp_widget_set_value(w, &v);
      break;
    }
    default:
      throw CameraError(CameraError::Kind::kUnsupported, where + ": setting '" + name + "' is a " +
                                                             std::string(SettingTypeName(s.type)) +
                                                             " widget, which lightcap does not set");
  }
  Check(rc, "gp_widget_set_value", where + ", " + name);
  Check(gp_camera_set_single_config(impl_->camera, name.c_str(), w, impl_->context.get()),
        "gp_camera_set_single_config", where + ", " + name + " = " + value);
  // Read back what the body now reports.
  CameraWidget* single = nullptr;
  Check(gp_camera_get_single_config(impl_->camera, name.c_str(), &single, impl_->context.get()),
        "gp_camera_get_single_config", where + ", " + name);
  const WidgetPtr single_owner(single);
  CameraWidgetType type = GP_WIDGET_TEXT;
  gp_widget_get_type(single, &type);
  return ValueText(single, type);
}

ShutterSpeedChoice GphotoCamera::SetShutterSpeed(double seconds) {
  const std::string where = impl_->Where();
  if (!(seconds > 0) || !std::isfinite(seconds))
    throw CameraError(CameraError::Kind::kUnsupported, where + ": shutter speed must be > 0 s");
  // The setting and its choices are looked up once per camera (a bracket sets it many times).
  if (!impl_->shutter) impl_->shutter = FindSetting(ExposureSetting::kShutterSpeed);
  const std::optional<CameraSetting>& s = *impl_->shutter;
  if (!s)
    throw CameraError(CameraError::Kind::kUnsupported,
                      where + ": the body has no shutter speed setting (looked for " +
                          ExposureSettingCandidates(ExposureSetting::kShutterSpeed) +
                          "; is the camlib's configuration supported, and the body in manual mode?)");
  if (s->type != CameraSetting::Type::kRadio && s->type != CameraSetting::Type::kMenu)
    throw CameraError(CameraError::Kind::kUnsupported, where + ": shutter speed setting '" + s->name + "' is a " +
                                                           std::string(SettingTypeName(s->type)) +
                                                           " widget, not a list of choices");
  ShutterSpeedChoice out;
  out.setting = s->name;
  out.requested_s = seconds;
  double best = INFINITY;
  for (const std::string& choice : s->choices) {
    const std::optional<double> t = ParseShutterSpeed(choice);
    if (!t) continue;
    const double stops = std::abs(std::log2(*t / seconds));
    if (stops < best) {
      best = stops;
      out.choice = choice;
      out.chosen_s = *t;
    }
  }
  if (out.choice.empty())
    throw CameraError(CameraError::Kind::kUnsupported, where + ": no timed choice in shutter speed setting '" +
                                                           s->name + "' (is the body in manual exposure mode M?)");
  out.exact = best < 0.01;
  const std::string readback = SetSetting(out.setting, out.choice);
  const std::optional<double> t = ParseShutterSpeed(readback);
  out.readback_s = t ? *t : out.chosen_s;
  return out;
}

CameraFilePath GphotoCamera::Capture() {
  if (!CanCapture())
    throw CameraError(CameraError::Kind::kUnsupported,
                      impl_->Where() + ": this camlib cannot capture (its abilities lack image capture)");
  ::CameraFilePath path{};
  Check(gp_camera_capture(impl_->camera, GP_CAPTURE_IMAGE, &path, impl_->context.get()), "gp_camera_capture",
        impl_->Where());
  return {path.folder, path.name};
}

void GphotoCamera::Download(const CameraFilePath& file, const std::filesystem::path& target) {
  const std::string where = impl_->Where() + ", " + file.Full();
  CameraFile* raw = nullptr;
  Check(gp_file_new(&raw), "gp_file_new", where);
  const std::unique_ptr<CameraFile, int (*)(CameraFile*)> owner(raw, gp_file_unref);
  Check(gp_camera_file_get(impl_->camera, file.folder.c_str(), file.name.c_str(), GP_FILE_TYPE_NORMAL, raw,
                           impl_->context.get()),
        "gp_camera_file_get", where);
  const char* data = nullptr;
  unsigned long size = 0;
  Check(gp_file_get_data_and_size(raw, &data, &size), "gp_file_get_data_and_size", where);
  std::filesystem::path tmp = target;
  tmp += ".part";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (out) out.write(data, static_cast<std::streamsize>(size));
    if (!out) throw InputError(tmp.string() + ": cannot write the downloaded image");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) throw InputError(target.string() + ": cannot write the downloaded image (" + ec.message() + ")");
}

void GphotoCamera::Delete(const CameraFilePath& file) {
  Check(gp_camera_file_delete(impl_->camera, file.folder.c_str(), file.name.c_str(), impl_->context.get()),
        "gp_camera_file_delete", impl_->Where() + ", " + file.Full());
}

CameraFileInfo GphotoCamera::FileInfo(const CameraFilePath& file) {
  ::CameraFileInfo info{};
  Check(gp_camera_file_get_info(impl_->camera, file.folder.c_str(), file.name.c_str(), &info, impl_->context.get()),
        "gp_camera_file_get_info", impl_->Where() + ", " + file.Full());
  CameraFileInfo out;
  const CameraFileInfoFile& f = info.file;
  if (f.fields & GP_FILE_INFO_TYPE) out.mime_type = f.type;
  if (f.fields & GP_FILE_INFO_SIZE) out.size_bytes = f.size;
  if (f.fields & GP_FILE_INFO_WIDTH) out.width = f.width;
  if (f.fields & GP_FILE_INFO_HEIGHT) out.height = f.height;
  if (f.fields & GP_FILE_INFO_MTIME) out.mtime_s = static_cast<int64_t>(f.mtime);
  return out;
}

std::vector<CameraFilePath> GphotoCamera::ListFiles(const std::string& folder) {
  const std::string where = impl_->Where() + ", " + folder;
  std::vector<CameraFilePath> out;
  ListPtr files = NewList(where);
  Check(gp_camera_folder_list_files(impl_->camera, folder.c_str(), files.get(), impl_->context.get()),
        "gp_camera_folder_list_files", where);
  for (int i = 0, n = gp_list_count(files.get()); i < n; ++i) {
    const char* name = nullptr;
    gp_list_get_name(files.get(), i, &name);
    if (name) out.push_back({folder, name});
  }
  ListPtr folders = NewList(where);
  Check(gp_camera_folder_list_folders(impl_->camera, folder.c_str(), folders.get(), impl_->context.get()),
        "gp_camera_folder_list_folders", where);
  for (int i = 0, n = gp_list_count(folders.get()); i < n; ++i) {
    const char* name = nullptr;
    gp_list_get_name(folders.get(), i, &name);
    if (!name) continue;
    const std::vector<CameraFilePath> sub = ListFiles(folder == "/" ? "/" + std::string(name) : folder + "/" + name);
    out.insert(out.end(), sub.begin(), sub.end());
  }
  return out;
}

}  // namespace lightcap::probe
