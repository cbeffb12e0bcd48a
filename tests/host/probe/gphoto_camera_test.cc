// Tests of host/probe/gphoto_camera and `lightcap probe` against the real libgphoto2, no fake library:
//  - its Directory Browse camlib (a folder as a camera, port disk:PATH): list, download, file info — always runs;
//  - its vusb virtual camera (a Nikon D750 inside a port library, driven by the installed ptp2 camlib through the
//    real PTP code): settings, shutter speeds set and read back, capture, download, a bracket end to end — needs
//    scripts/vusb.sh (scripts/test.sh runs it) and skips visibly without it;
//  - a missing camera: one clear line and exit 1.
#include "host/probe/gphoto_camera.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <set>

#include "common/session/probe_files.h"
#include "common/session/session_log.h"
#include "tests/testing/test_support.h"

namespace lightcap::probe {
namespace {

namespace fs = std::filesystem;
using ::lightcap::testing::CommandResult;
using ::lightcap::testing::RunCommand;
using ::lightcap::testing::ScratchDir;

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A small deterministic JPEG (a colour ramp) of w × h.
void WriteJpeg(const fs::path& path, int w, int h, int shade) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(255 * x / w, 255 * y / h, shade);
  ASSERT_TRUE(cv::imwrite(path.string(), m)) << path;
}

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

// ---------------------------------------------------------------------------------------------------------------
// Shutter speed text as bodies write it.

TEST(ParseShutterSpeed, ReadsTheForms) {
  EXPECT_DOUBLE_EQ(*ParseShutterSpeed("1/8000"), 1.0 / 8000);
  EXPECT_DOUBLE_EQ(*ParseShutterSpeed("1/8000s"), 1.0 / 8000);
  EXPECT_DOUBLE_EQ(*ParseShutterSpeed("0.5"), 0.5);
  EXPECT_DOUBLE_EQ(*ParseShutterSpeed("30"), 30.0);
  EXPECT_DOUBLE_EQ(*ParseShutterSpeed("30s"), 30.0);
  EXPECT_DOUBLE_EQ(*ParseShutterSpeed("30\""), 30.0);
  EXPECT_DOUBLE_EQ(*ParseShutterSpeed("0.0012s"), 0.0012);  // ptp2's generic ExposureTime text
  EXPECT_DOUBLE_EQ(*ParseShutterSpeed(" 1/3.2 "), 1.0 / 3.2);
}

TEST(ParseShutterSpeed, RefusesBulbAndNonsenseWithAReason) {
  std::string why;
  EXPECT_FALSE(ParseShutterSpeed("bulb", &why));
  EXPECT_NE(why.find("not a fixed exposure time"), std::string::npos) << why;
  EXPECT_FALSE(ParseShutterSpeed("Bulb", &why));
  EXPECT_FALSE(ParseShutterSpeed("", &why));
  EXPECT_FALSE(ParseShutterSpeed("1/0", &why));
  EXPECT_FALSE(ParseShutterSpeed("0", &why));
  EXPECT_NE(why.find("> 0"), std::string::npos) << why;
  EXPECT_FALSE(ParseShutterSpeed("fast", &why));
  EXPECT_NE(why.find("not a shutter speed"), std::string::npos) << why;
}

// ---------------------------------------------------------------------------------------------------------------
// Directory Browse: a folder as a camera.

TEST(DirectoryBrowse, ListsDownloadsAndDescribesTheFiles) {
  const fs::path dir = ScratchDir();  // (each call empties it)
  const fs::path card = dir / "card";
  fs::create_directories(card / "DCIM" / "100TEST");
  WriteJpeg(card / "a.jpg", 64, 48, 10);
  WriteJpeg(card / "DCIM" / "100TEST" / "b.jpg", 80, 40, 20);
  WriteJpeg(card / "DCIM" / "100TEST" / "c.jpg", 32, 32, 30);

  GphotoCamera camera = GphotoCamera::Open({"Directory Browse", "disk:" + card.string()});
  EXPECT_EQ(camera.model(), "Directory Browse");
  EXPECT_FALSE(camera.CanCapture());
  const std::vector<CameraFilePath> files = camera.ListFiles("/");
  std::set<std::string> names;
  for (const CameraFilePath& f : files) names.insert(f.Full());
  EXPECT_EQ(names, (std::set<std::string>{"/a.jpg", "/DCIM/100TEST/b.jpg", "/DCIM/100TEST/c.jpg"}));

  const fs::path out = dir / "downloaded";
  fs::create_directories(out);
  for (const CameraFilePath& f : files) {
    camera.Download(f, out / f.name);
    const fs::path original = card / fs::path(f.Full()).relative_path();
    EXPECT_EQ(ReadBytes(out / f.name), ReadBytes(original)) << f.Full();
    const CameraFileInfo info = camera.FileInfo(f);
    EXPECT_EQ(info.mime_type, "image/jpeg") << f.Full();
    EXPECT_EQ(info.size_bytes, fs::file_size(original)) << f.Full();
  }
  // No exposure settings: Directory Browse has no configuration; capture is refused in one line.
  EXPECT_FALSE(camera.FindSetting(ExposureSetting::kShutterSpeed));
  try {
    camera.Capture();
    ADD_FAILURE() << "Directory Browse captured";
  } catch (const CameraError& e) {
    EXPECT_EQ(e.kind(), CameraError::Kind::kUnsupported);
    EXPECT_NE(std::string(e.what()).find("Directory Browse on disk:"), std::string::npos) << e.what();
  }
}

TEST(DirectoryBrowse, AFailingCallIsOneLineNamingTheCallTheCameraAndTheResult) {
  const fs::path card = ScratchDir() / "card";
  fs::create_directories(card);
  WriteJpeg(card / "a.jpg", 16, 16, 0);
  GphotoCamera camera = GphotoCamera::Open({"Directory Browse", "disk:" + card.string()});
  try {
    camera.FileInfo({"/", "missing.jpg"});
    ADD_FAILURE() << "no error for a missing file";
  } catch (const CameraError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("gp_camera_file_get_info (Directory Browse on disk:" + card.string() + ", /missing.jpg): ", 0),
              0u)
        << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_NE(what.find("(-"), std::string::npos) << "the gp result code: " << what;
  }
}

TEST(DirectoryBrowse, AnUnknownModelIsOneLine) {
  try {
    GphotoCamera::Open({"Fishy Cam 3000", "disk:/tmp"});
    ADD_FAILURE() << "opened an unknown model";
  } catch (const CameraError& e) {
    EXPECT_EQ(e.kind(), CameraError::Kind::kNoCamera);
    EXPECT_EQ(std::string(e.what()).rfind("libgphoto2 knows no camera model 'Fishy Cam 3000'", 0), 0u) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------------------------
// A missing camera: a port-library folder (IOLIBS) holding only the serial port library, which autodetection does
// not probe, so no USB port exists and nothing real can answer either; and no port library at all.

constexpr const char* kNoCameraLine =
    "lightcap: no camera found by libgphoto2 (gphoto2 --auto-detect lists none); connect the probe DSLR by USB and "
    "switch it on\n";

// The installed serial port library: <libdir>/libgphoto2_port/<version>/serial.so.
fs::path SerialIolib() {
  for (const char* libdir : {"/usr/lib/x86_64-linux-gnu", "/usr/lib/aarch64-linux-gnu", "/usr/lib"}) {
    if (!fs::is_directory(fs::path(libdir) / "libgphoto2_port")) continue;
    for (const fs::directory_entry& v : fs::directory_iterator(fs::path(libdir) / "libgphoto2_port"))
      if (fs::exists(v.path() / "serial.so")) return v.path() / "serial.so";
  }
  return {};
}

class MissingCamera : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ScratchDir();
    fs::create_directories(dir_ / "serial_only");
    fs::create_directories(dir_ / "no_iolibs");
    fs::create_directories(dir_ / "session");
    fs::create_symlink(SerialIolib(), dir_ / "serial_only" / "serial.so");
    env_ = "IOLIBS=" + Quoted((dir_ / "serial_only").string()) + " ";
  }
  CommandResult Lightcap(const std::string& args) { return RunCommand(env_ + LIGHTCAP_CLI_PATH + " " + args); }
  fs::path dir_;
  std::string env_;
};

TEST_F(MissingCamera, CaptureSaysSoInOneLineAndExitsOne) {
  const CommandResult r =
      Lightcap("probe capture --session " + Quoted((dir_ / "session").string()) + " --camera-id probe");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err, kNoCameraLine);
  EXPECT_FALSE(fs::exists(dir_ / "session" / "probes" / "captures.yaml"));
}

TEST_F(MissingCamera, ListSaysSoInOneLineAndExitsOne) {
  const CommandResult r = Lightcap("probe list");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err, kNoCameraLine);
  EXPECT_EQ(r.out, "");
}

TEST_F(MissingCamera, APortThatDoesNotExistIsOneLine) {
  const CommandResult r = Lightcap("probe config --camera 'Nikon DSC D750' --port usb:999,999");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.rfind("lightcap: libgphoto2 has no port 'usb:999,999' (", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(MissingCamera, BadBracketIsBadInputBeforeAnyCamera) {
  const CommandResult r = Lightcap("probe capture --session " + Quoted((dir_ / "session").string()) +
                                   " --camera-id probe --bracket '1/100,bulb'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("lightcap: --bracket: item 2: 'bulb' is not a fixed exposure time", 0), 0u) << r.err;
}

TEST_F(MissingCamera, NoPortLibraryAtAllIsOneLine) {
  const CommandResult r =
      RunCommand("IOLIBS=" + Quoted((dir_ / "no_iolibs").string()) + " " + LIGHTCAP_CLI_PATH + " probe list");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err, "lightcap: no camera found: libgphoto2 loaded no port library (IOLIBS=" +
                       (dir_ / "no_iolibs").string() + "; install libgphoto2-port12, or unset IOLIBS)\n");
}

TEST_F(MissingCamera, OpenThrowsNoCamera) {
  ASSERT_EQ(setenv("IOLIBS", (dir_ / "serial_only").c_str(), 1), 0);
  try {
    GphotoCamera::Open({});
    ADD_FAILURE() << "opened a camera with no port library";
  } catch (const CameraError& e) {
    EXPECT_EQ(e.kind(), CameraError::Kind::kNoCamera);
    EXPECT_EQ(std::string("lightcap: ") + e.what() + "\n", kNoCameraLine);
  }
  unsetenv("IOLIBS");
}

// ---------------------------------------------------------------------------------------------------------------
// The vusb virtual Nikon D750 through the real ptp2 camlib.
//
// Quirks (libgphoto2 2.5.30): the port path "vusb:>FILE" makes vcamera record the PTP traffic into FILE and answer
// as the virtual body (a path without '>' would *replay* FILE instead); the USB match then compares the model's
// USB ids with ids read from a file of that name, which does not exist, so only a model with ids 0:0 matches: the
// generic "USB PTP Class Camera", which ptp2 then drives as the Nikon that the device info announces. The virtual
// card is the folder compiled into vusb.so (scripts/vusb.sh); a capture duplicates one of its JPEGs.

fs::path VusbDir() {
  const char* env = std::getenv("LIGHTCAP_VUSB_DIR");
  return env && *env ? fs::path(env) : fs::path(LIGHTCAP_VUSB_DIR);
}

constexpr const char* kVusbModel = "USB PTP Class Camera";
constexpr int kCardWidth = 96, kCardHeight = 64;

class Vusb : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path dir = VusbDir();
    if (!fs::exists(dir / "iolibs" / "vusb.so"))
      GTEST_SKIP() << "libgphoto2's vusb virtual camera is not built (" << (dir / "iolibs" / "vusb.so").string()
                   << " missing): run scripts/vusb.sh " << dir.string()
                   << " (scripts/test.sh does), or point LIGHTCAP_VUSB_DIR at its folder";
    iolibs_ = dir / "iolibs";
    // The card's JPEG (the only one: a capture duplicates the first it finds), written through a rename so that a
    // parallel test never sees half a file.
    const fs::path card = dir / "vcamera" / "DCIM" / "100NIKON";
    fs::create_directories(card);
    const cv::Mat present = cv::imread((card / "DSC_0001.JPG").string());
    if (present.cols != kCardWidth || present.rows != kCardHeight) {
      const fs::path tmp = dir / ("card_" + std::to_string(getpid()) + ".jpg");
      WriteJpeg(tmp, kCardWidth, kCardHeight, 128);
      fs::rename(tmp, card / "DSC_0001.JPG");
    }
    scratch_ = ScratchDir();
    // vcamera records the PTP traffic there; libgphoto2 keeps a USB port path in 64 bytes (a longer one fails
    // with "Error loading a library"), so it is short, not in the scratch folder.
    traffic_ = fs::temp_directory_path() / ("lcvusb" + std::to_string(getpid()) + ".rec");
    port_ = "vusb:>" + traffic_.string();
    ASSERT_EQ(setenv("IOLIBS", iolibs_.c_str(), 1), 0);
  }
  void TearDown() override {
    unsetenv("IOLIBS");
    if (!traffic_.empty()) fs::remove(traffic_);
  }
  CommandResult Lightcap(const std::string& args) {
    return RunCommand("IOLIBS=" + Quoted(iolibs_.string()) + " " + LIGHTCAP_CLI_PATH + " " + args);
  }
  std::string CameraArgs() const { return "--camera " + Quoted(kVusbModel) + " --port " + Quoted(port_); }

  fs::path iolibs_, scratch_, traffic_;
  std::string port_;
};

TEST_F(Vusb, FindsTheExposureSettingsByNameWithFallbacks) {
  GphotoCamera camera = GphotoCamera::Open({kVusbModel, port_});
  EXPECT_TRUE(camera.CanCapture());
  const std::optional<CameraSetting> shutter = camera.FindSetting(ExposureSetting::kShutterSpeed);
  ASSERT_TRUE(shutter);
  EXPECT_EQ(shutter->name, "shutterspeed");
  EXPECT_EQ(shutter->label, "Shutter Speed");
  EXPECT_EQ(shutter->type, CameraSetting::Type::kRadio);
  EXPECT_EQ(shutter->choices.size(), 9u);  // vcamera's nine ExposureTime values, 1 s … 1/10000 s
  const std::optional<CameraSetting> aperture = camera.FindSetting(ExposureSetting::kAperture);
  ASSERT_TRUE(aperture);
  EXPECT_EQ(aperture->name, "f-number");  // not "aperture": the first fallback
  EXPECT_EQ(aperture->choices.size(), 18u);
  EXPECT_FALSE(camera.FindSetting(ExposureSetting::kIso));  // vcamera has no ExposureIndex
}

TEST_F(Vusb, SetsShutterSpeedsAndReadsThemBack) {
  GphotoCamera camera = GphotoCamera::Open({kVusbModel, port_});
  struct Case {
    double requested_s;
    double expected_s;
    bool exact;
  };
  // vcamera offers 1, 1/10, 1/20, 1/50, 1/100, 1/200, 1/400, 12/10000 and 1/10000 s.
  for (const Case& c :
       {Case{1.0, 1.0, true}, Case{0.1, 0.1, true}, Case{0.01, 0.01, true}, Case{1.0 / 400, 0.0025, true},
        Case{1.0 / 1000, 0.0012, false}, Case{3.0, 1.0, false}, Case{1.0 / 8000, 0.0001, false}}) {
    const ShutterSpeedChoice s = camera.SetShutterSpeed(c.requested_s);
    EXPECT_EQ(s.setting, "shutterspeed");
    EXPECT_DOUBLE_EQ(s.chosen_s, c.expected_s) << c.requested_s;
    EXPECT_DOUBLE_EQ(s.readback_s, c.expected_s) << c.requested_s;
    EXPECT_EQ(s.exact, c.exact) << c.requested_s;
    // And the body reports it on a fresh read of the tree.
    EXPECT_EQ(camera.FindSetting(ExposureSetting::kShutterSpeed)->value, s.choice);
  }
}

TEST_F(Vusb, CapturesDownloadsAndDeletes) {
  GphotoCamera camera = GphotoCamera::Open({kVusbModel, port_});
  const CameraFilePath shot = camera.Capture();
  EXPECT_NE(shot.folder.find("DCIM"), std::string::npos) << shot.Full();
  EXPECT_EQ(fs::path(shot.name).extension(), ".JPG") << shot.Full();
  const CameraFileInfo info = camera.FileInfo(shot);
  EXPECT_EQ(info.mime_type, "image/jpeg");
  camera.Download(shot, scratch_ / "shot.jpg");
  const cv::Mat image = cv::imread((scratch_ / "shot.jpg").string());
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, kCardWidth);
  EXPECT_EQ(image.rows, kCardHeight);
  EXPECT_EQ(info.size_bytes, fs::file_size(scratch_ / "shot.jpg"));
  ASSERT_TRUE(camera.CanDelete());
  camera.Delete(shot);
  for (const CameraFilePath& f : camera.ListFiles("/")) EXPECT_NE(f.Full(), shot.Full());
}

TEST_F(Vusb, ConfigCommandSaysWhatTheBodyCallsTheSettings) {
  const CommandResult r = Lightcap("probe config " + CameraArgs());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("shutter speed: this body calls it 'shutterspeed'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("aperture: this body calls it 'f-number'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ISO: none (looked for iso, isospeed, exposureindex"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'0.0025s'"), std::string::npos) << "the choices: " << r.out;
}

// `lightcap probe capture` as a process: a bracket, then a single exposure appended, then the errors.
TEST_F(Vusb, CaptureCommandWritesTheBracketAndCapturesYaml) {
  const fs::path session = scratch_ / "session";
  fs::create_directories(session);
  const std::string base = "probe capture --session " + Quoted(session.string()) + " " + CameraArgs();
  const auto now_ns = [] {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  };
  const int64_t before = now_ns();
  const CommandResult r = Lightcap(base + " --camera-id probe --aperture 8 --bracket '1,1/10,1/100,1/400,1/1000'");
  const int64_t after = now_ns();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 1/1000 s is not on this body: the nearest choice, said on stderr.
  EXPECT_NE(r.err.find("bracket 4: 1/1000 s requested, nearest choice '0.0012s'"), std::string::npos) << r.err;

  session::ProbeCaptures caps = session::ReadProbeCaptures(session / "probes" / "captures.yaml");
  EXPECT_EQ(caps.camera_id, "probe");
  ASSERT_EQ(caps.captures.size(), 1u);
  const session::ProbeCapture& c = caps.captures[0];
  EXPECT_EQ(c.probe_index, 0);
  EXPECT_GT(c.capture_timestamp_ns, before);
  EXPECT_LT(c.capture_timestamp_ns, after);
  const std::vector<double> expected{1.0, 0.1, 0.01, 0.0025, 0.0012};
  ASSERT_EQ(c.brackets.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(c.brackets[k].file, "probes/probe_0000_b" + std::to_string(k) + ".jpg");
    EXPECT_DOUBLE_EQ(c.brackets[k].exposure_time_s, expected[k]) << k;
    const cv::Mat image = cv::imread((session / c.brackets[k].file).string());
    EXPECT_EQ(image.cols, kCardWidth) << c.brackets[k].file;
  }

  // A single exposure at the body's current shutter speed (a fresh vcamera starts at 1/100 s), appended.
  const CommandResult single = Lightcap(base);
  ASSERT_EQ(single.exit_code, 0) << single.err;
  caps = session::ReadProbeCaptures(session / "probes" / "captures.yaml");
  ASSERT_EQ(caps.captures.size(), 2u);
  ASSERT_EQ(caps.captures[1].brackets.size(), 1u);
  EXPECT_EQ(caps.captures[1].brackets[0].file, "probes/probe_0001.jpg");
  EXPECT_DOUBLE_EQ(caps.captures[1].brackets[0].exposure_time_s, 0.01);
  EXPECT_TRUE(fs::exists(session / "probes" / "probe_0001.jpg"));

  // A hand-eye station goes to handeye/.
  const CommandResult station = Lightcap(base + " --purpose hand_eye --camera-id probe --bracket 1/100");
  ASSERT_EQ(station.exit_code, 0) << station.err;
  EXPECT_EQ(session::ReadProbeCaptures(session / "handeye" / "captures.yaml").captures.at(0).brackets.at(0).file,
            "handeye/capture_0000_b0.jpg");

  // Bad input, before the camera: an index past the end; an ISO on a body without one is a camera error.
  const CommandResult gap = Lightcap(base + " --index 5");
  EXPECT_EQ(gap.exit_code, 2) << gap.err;
  EXPECT_NE(gap.err.find("--index 5: "), std::string::npos) << gap.err;
  const CommandResult iso = Lightcap(base + " --iso 100");
  EXPECT_EQ(iso.exit_code, 1) << iso.err;
  EXPECT_NE(iso.err.find("no ISO setting (looked for iso, isospeed, exposureindex"), std::string::npos) << iso.err;
  EXPECT_EQ(session::ReadProbeCaptures(session / "probes" / "captures.yaml").captures.size(), 2u);
}

// Issue 8 × 9: a capture taken while `lightcap serve` records the session is marked in the live log too, with
// the same timestamp, files and exposure times as captures.yaml.
TEST_F(Vusb, CaptureInALiveSessionIsMarkedInTheLog) {
  const fs::path session = scratch_ / "live";
  std::ofstream(scratch_ / "studio.yaml")
      << "format: lightcap.studio/1\nname: t\n"
         "pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.1, circle_diameter_m: 0.07}\n"
         "cameras:\n  - {id: w0, role: witness, intrinsics: {model: pinhole_brown_conrady, image_width: 640, "
         "image_height: 480}}\n";
  const std::string serve = std::string(LIGHTCAP_CLI_PATH) + " serve --insecure --bind tcp://127.0.0.1:* --session " +
                            Quoted(session.string()) + " --studio " + Quoted((scratch_ / "studio.yaml").string()) +
                            " --status-interval 0";
  ASSERT_EQ(std::system(("(" + serve + " > " + Quoted((scratch_ / "serve.out").string()) + " 2>&1 &)").c_str()), 0);
  for (int i = 0; i < 500 && !fs::exists(session / "serve.json"); ++i) usleep(10000);
  ASSERT_TRUE(fs::exists(session / "serve.json"));
  const CommandResult r = Lightcap("probe capture --session " + Quoted(session.string()) + " " + CameraArgs() +
                                   " --camera-id probe --bracket '1/10,1/100'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("marked in the live session"), std::string::npos) << r.out << r.err;
  const CommandResult stop = RunCommand(std::string(LIGHTCAP_CLI_PATH) + " ctl " + Quoted(session.string()) + " stop");
  EXPECT_EQ(stop.exit_code, 0) << stop.err;
  for (int i = 0; i < 500 && fs::exists(session / "serve.json"); ++i) usleep(10000);  // removed at a clean stop
  const session::ProbeCapture c = session::ReadProbeCaptures(session / "probes" / "captures.yaml").captures.at(0);
  session::SessionLogReader reader(std::vector<fs::path>{session / "log" / "features.lclog"});
  v1::SessionRecord record;
  int marks = 0;
  while (reader.Next(&record)) {
    if (!record.has_probe_capture()) continue;
    ++marks;
    const v1::ProbeCaptureEvent& e = record.probe_capture();
    EXPECT_EQ(e.probe_index(), 0u);
    EXPECT_EQ(e.capture_timestamp_ns(), c.capture_timestamp_ns);
    ASSERT_EQ(e.image_files_size(), 2);
    ASSERT_EQ(e.exposure_times_s_size(), 2);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(e.image_files(k), c.brackets.at(static_cast<std::size_t>(k)).file);
      EXPECT_DOUBLE_EQ(e.exposure_times_s(k), c.brackets.at(static_cast<std::size_t>(k)).exposure_time_s);
    }
  }
  EXPECT_EQ(marks, 1);
}

}  // namespace
}  // namespace lightcap::probe
