// The probe DSLR driven through libgphoto2 (issue 9; docs/capture.md "Camera control"): detect, open, read and
// set the exposure settings, capture, download, release. libgphoto2's types stay in gphoto_camera.cc (pimpl).
//
//   GphotoCamera camera = GphotoCamera::Open({});                 // the first camera libgphoto2 detects
//   std::optional<CameraSetting> s = camera.FindSetting(ExposureSetting::kShutterSpeed);  // "shutterspeed" …
//   ShutterSpeedChoice c = camera.SetShutterSpeed(1.0 / 500);    // the nearest choice the body offers
//   CameraFilePath shot = camera.Capture();                       // GP_CAPTURE_IMAGE
//   camera.Download(shot, "session/probes/probe_0000_b0.jpg");
//   camera.Delete(shot);                                          // when camera.CanDelete()
//
// Every libgphoto2 failure throws CameraError whose what() is one line naming the call, the camera (model and
// port) and gp_result_as_string, e.g. "gp_camera_capture (Nikon DSC D750 on usb:001,004): I/O in progress
// (-110)". A missing camera is CameraError with kind kNoCamera and the line "no camera found by libgphoto2 …".
// Not thread-safe: one thread drives one camera.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lightcap::probe {

class CameraError : public std::runtime_error {
 public:
  enum class Kind {
    kNoCamera,     // nothing detected, or not at the requested port / with the requested model
    kLibrary,      // a libgphoto2 call failed
    kUnsupported,  // the body or camlib cannot do what was asked (capture with Directory Browse, no such setting)
  };
  CameraError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

// One camera gp_camera_autodetect lists: model as libgphoto2 names it ("Nikon DSC D750"), port ("usb:001,004").
struct DetectedCamera {
  std::string model;
  std::string port;
};

// Every camera libgphoto2 detects now (USB and the like; never Directory Browse, which needs an explicit port).
// Empty when there is none. Throws CameraError (kLibrary) when libgphoto2 itself fails.
std::vector<DetectedCamera> DetectCameras();

// Which camera to open: both empty = the first one detected; a model only = the first detected with that model;
// a port only = the camera detected at that port; both = exactly that (no detection: how "Directory Browse" with
// port "disk:/some/folder" is opened).
struct CameraSelector {
  std::string model;
  std::string port;
};

// One widget of the configuration tree.
struct CameraSetting {
  enum class Type { kWindow, kSection, kText, kRange, kToggle, kRadio, kMenu, kButton, kDate };
  std::string name;   // widget name, the key for SetSetting ("shutterspeed")
  std::string label;  // what the body shows ("Shutter Speed")
  std::string path;   // "/main/capturesettings/shutterspeed"
  Type type = Type::kText;
  std::string value;                 // current value as text (radio/menu/text as is, range/toggle/date numbers)
  std::vector<std::string> choices;  // radio/menu only, in the body's order
  double range_min = 0, range_max = 0, range_step = 0;  // range only
  bool read_only = false;
};
std::string_view SettingTypeName(CameraSetting::Type type);  // "radio", "range", …

// The exposure settings a probe capture uses. Looked up by widget name, in order, then by label:
//   shutter speed: shutterspeed, shutterspeed2, exposuretime; label "Shutter Speed"
//   aperture:      aperture, f-number, fnumber; label "Aperture", "F-Number"
//   ISO:           iso, isospeed, exposureindex; label "ISO Speed", "ISO"
enum class ExposureSetting { kShutterSpeed, kAperture, kIso };
std::string_view ExposureSettingName(ExposureSetting setting);  // "shutter speed", "aperture", "ISO"
// The widget names and labels tried for `setting`, as "shutterspeed, shutterspeed2, exposuretime, label 'Shutter
// Speed'" (for messages).
std::string ExposureSettingCandidates(ExposureSetting setting);

// Seconds from a shutter speed's text as bodies write it: "1/8000", "1/8000s", "0.5", "30", "30s", "30\"",
// "0.0010s", "1/3.2". Refuses (nullopt, *why says why) "bulb", "time", "auto", empty or non-positive text.
std::optional<double> ParseShutterSpeed(std::string_view text, std::string* why = nullptr);

// The choice SetShutterSpeed picked: the one nearest in log time (stops) to the request.
struct ShutterSpeedChoice {
  std::string setting;  // widget name set ("shutterspeed")
  std::string choice;   // choice text set ("1/500")
  double requested_s = 0;
  double chosen_s = 0;    // ParseShutterSpeed(choice)
  double readback_s = 0;  // parsed from the value read back after setting (the exposure time recorded)
  bool exact = false;     // |log2(chosen/requested)| < 0.01 stop
};

// A file on the camera.
struct CameraFilePath {
  std::string folder;  // "/store_00010001/DCIM/100NIKON"
  std::string name;    // "DSC_0001.JPG"
  std::string Full() const { return folder == "/" ? "/" + name : folder + "/" + name; }
};

// What the camlib knows of a file (fields it does not report stay empty / 0).
struct CameraFileInfo {
  std::string mime_type;  // "image/jpeg"
  uint64_t size_bytes = 0;
  uint32_t width = 0, height = 0;
  int64_t mtime_s = 0;  // seconds since the Unix epoch
};

class GphotoCamera {
 public:
  // Opens the camera `selector` names (gp_camera_init). Throws CameraError: kNoCamera with one line saying what
  // was looked for, kLibrary for a failing call.
  static GphotoCamera Open(const CameraSelector& selector);
  GphotoCamera(GphotoCamera&&) noexcept;
  GphotoCamera& operator=(GphotoCamera&&) noexcept;
  ~GphotoCamera();  // gp_camera_exit, gp_camera_unref, the context: never throws

  const std::string& model() const;
  const std::string& port() const;
  bool CanCapture() const;  // the camlib's abilities list GP_OPERATION_CAPTURE_IMAGE
  bool CanConfigure() const;
  bool CanDelete() const;  // GP_FILE_OPERATION_DELETE

  // The whole configuration tree, depth first (sections included). Empty when the camlib has no configuration.
  std::vector<CameraSetting> ListConfig();
  // The widget the body uses for `setting` (see ExposureSetting), or nullopt when it has none of them.
  std::optional<CameraSetting> FindSetting(ExposureSetting setting);
  // Sets widget `name` to `value`: for radio/menu exactly one of its choices (else CameraError kUnsupported
  // listing them), for range a number, for toggle 0/1, for text the text. Returns the value read back.
  std::string SetSetting(const std::string& name, const std::string& value);
  // Sets the shutter speed to the choice nearest `seconds` (in stops) and reads it back. Throws CameraError
  // kUnsupported when the body has no shutter speed setting or no parseable choice.
  ShutterSpeedChoice SetShutterSpeed(double seconds);

  // One still (gp_camera_capture GP_CAPTURE_IMAGE): where the body stored it.
  CameraFilePath Capture();
  // Writes the file to `target` (its folder must exist), through a temporary file and a rename.
  void Download(const CameraFilePath& file, const std::filesystem::path& target);
  void Delete(const CameraFilePath& file);
  CameraFileInfo FileInfo(const CameraFilePath& file);
  // Every file under `folder`, depth first, folders and names in the camlib's order.
  std::vector<CameraFilePath> ListFiles(const std::string& folder = "/");

 private:
  struct Impl;
  explicit GphotoCamera(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lightcap::probe
