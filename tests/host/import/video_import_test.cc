// Videos through `lightcap import` (as a process): OpenCV's real stereo pair left/right01–14 written as one video
// per camera with a real codec (FFmpeg's MPEG-4 through cv::VideoWriter), each photo held still for 0.8 s and the
// board moving into place between them, must give the views the image folders give — every photo once, never a
// frame of the motion — and the same calibration within its σ. A camera whose recording started later is placed
// with --start. The errors of docs/import.md "Videos" are one line each.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/io/calibration_file.h"
#include "common/session/session_log.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

constexpr double kFps = 10.0;
constexpr int kHold = 8;    // frames each photo is held still (0.8 s)
constexpr int kMotion = 2;  // frames of the board moving into place before it (10 px per frame)

testing::CommandResult Lightcap(const std::string& args) {
  return testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args);
}

std::vector<std::filesystem::path> Photos(const std::filesystem::path& data, const char* side) {
  std::vector<std::filesystem::path> out;
  for (int i = 1; i <= 14; ++i) {
    if (i == 10) continue;  // OpenCV ships no left10/right10
    char name[32];
    std::snprintf(name, sizeof(name), "%s%02d.jpg", side, i);
    out.push_back(data / name);
  }
  return out;
}

// Each photo: kMotion frames shifted by (kMotion − m)·10 px (the board moving in), then kHold still frames;
// `skip` frames left out at the start (a recorder started later).
void WriteVideo(const std::filesystem::path& file, const std::vector<std::filesystem::path>& photos, int skip = 0) {
  cv::VideoWriter writer;
  int written = 0;
  for (const std::filesystem::path& photo : photos) {
    const cv::Mat image = cv::imread(photo.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << photo;
    if (!writer.isOpened()) {
      writer.open(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), kFps, image.size());
      ASSERT_TRUE(writer.isOpened()) << file;
      writer.set(cv::VIDEOWRITER_PROP_QUALITY, 100);
    }
    for (int m = 0; m < kMotion + kHold; ++m) {
      cv::Mat frame = image;  // still; a moving frame is a new image (warpAffine cannot work in place)
      if (m < kMotion) {
        frame = cv::Mat();
        const double shift = 10.0 * (kMotion - m);
        const cv::Matx23d T(1, 0, shift, 0, 1, 0.5 * shift);
        cv::warpAffine(image, frame, T, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      }
      if (written++ >= skip) writer.write(frame);
    }
  }
}

// Per camera id, the logged pattern points of each FeatureFrame that has one, in log order.
std::map<std::string, std::vector<std::vector<cv::Point2f>>> LoggedPatterns(const std::filesystem::path& session) {
  session::SessionLogReader reader{session::SessionPaths(session)};
  std::map<std::string, std::vector<std::vector<cv::Point2f>>> out;
  v1::SessionRecord r;
  while (reader.Next(&r)) {
    if (!r.has_envelope() || !r.envelope().has_features() || !r.envelope().features().has_pattern()) continue;
    const v1::PatternDetection& p = r.envelope().features().pattern();
    std::vector<cv::Point2f> points;
    for (int i = 0; i + 1 < p.xy_size(); i += 2) points.emplace_back(p.xy(i), p.xy(i + 1));
    out[r.envelope().header().unit_id()].push_back(points);
  }
  return out;
}

double RmsDifference(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::pow(cv::norm(a[i] - b[i]), 2);
  return std::sqrt(s / static_cast<double>(a.size()));
}

class RealStereoVideo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::filesystem::path data = testing::FindData("opencv_chessboard_640x480");
    if (data.empty()) return;
    dir_ = new std::filesystem::path(testing::ScratchDir());
    for (const char* side : {"left", "right"}) {
      std::filesystem::create_directories(*dir_ / side);
      for (const std::filesystem::path& p : Photos(data, side))
        std::filesystem::create_symlink(p, *dir_ / side / p.filename());
      WriteVideo(*dir_ / (std::string(side) + ".mp4"), Photos(data, side));
    }
    WriteVideo(*dir_ / "right_late.mp4", Photos(data, "right"), 3);  // started 0.3 s after the left one
    const std::string pattern = " --pattern chessboard:6x9:0.025";
    folders_ = new testing::CommandResult(Lightcap("import --out " + Path("folders") + pattern + " --camera left " +
                                                   Path("left") + " --camera right " + Path("right")));
    videos_ = new testing::CommandResult(Lightcap("import --out " + Path("videos") + pattern + " --camera left " +
                                                  Path("left.mp4") + " --camera right " + Path("right.mp4")));
    late_ = new testing::CommandResult(Lightcap("import --out " + Path("late") + pattern + " --camera left " +
                                                Path("left.mp4") + " --camera right " + Path("right_late.mp4") +
                                                " --start right 0.3"));
  }
  static void TearDownTestSuite() {
    delete folders_;
    delete videos_;
    delete late_;
    delete dir_;
  }
  void SetUp() override {
    if (dir_ == nullptr) GTEST_SKIP() << "no opencv_chessboard_640x480 under " << testing::DataDir();
    ASSERT_EQ(folders_->exit_code, 0) << folders_->err;
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }

  static std::filesystem::path* dir_;
  static testing::CommandResult* folders_;
  static testing::CommandResult* videos_;
  static testing::CommandResult* late_;
};
std::filesystem::path* RealStereoVideo::dir_ = nullptr;
testing::CommandResult* RealStereoVideo::folders_ = nullptr;
testing::CommandResult* RealStereoVideo::videos_ = nullptr;
testing::CommandResult* RealStereoVideo::late_ = nullptr;

// Every photo is one view (held 0.8 s, sampled every 0.5 s: once or twice, the second a duplicate), no frame of
// the motion is one, and the detections are the photos' up to the codec's loss.
void ExpectTheFoldersViews(const testing::CommandResult& r, const std::string& session,
                           const std::string& folders) {
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("left: pattern found in 13 of 13 views"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("right: pattern found in 13 of 13 views"), std::string::npos) << r.out;
  const auto video = LoggedPatterns(session), images = LoggedPatterns(folders);
  for (const char* cam : {"left", "right"}) {
    ASSERT_EQ(video.at(cam).size(), images.at(cam).size()) << cam;
    double worst = 0;
    for (std::size_t v = 0; v < video.at(cam).size(); ++v) {
      ASSERT_EQ(video.at(cam)[v].size(), images.at(cam)[v].size());
      worst = std::max(worst, RmsDifference(video.at(cam)[v], images.at(cam)[v]));
    }
    std::printf("%s %s: worst view's RMS difference to the photos' detections %.3f px\n", session.c_str(), cam,
                worst);
    // A moving frame taken for a view would be ≥ 10 px off; the codec's loss moves corners by a small fraction of
    // the 0.2–0.4 px these photos calibrate to.
    EXPECT_LT(worst, 0.1) << cam;
  }
}

TEST_F(RealStereoVideo, EveryPhotoIsOneViewAndNoFrameOfTheMotion) {
  ExpectTheFoldersViews(*videos_, Path("videos"), Path("folders"));
  EXPECT_NE(videos_->out.find("detections dropped: the pattern was moving"), std::string::npos) << videos_->out;
}

TEST_F(RealStereoVideo, ALateRecorderIsPlacedByItsStart) {
  ExpectTheFoldersViews(*late_, Path("late"), Path("folders"));
}

TEST_F(RealStereoVideo, CalibrationEqualsTheFoldersWithinItsSigma) {
  ASSERT_EQ(videos_->exit_code, 0) << videos_->err;
  for (const char* s : {"folders", "videos"}) {
    const testing::CommandResult c = Lightcap("calibrate " + Path(s) + " --out " + Path(s) + "/out");
    ASSERT_EQ(c.exit_code, 0) << c.err;
  }
  const MultiCameraCalibration a = ReadCalibrationFile(*dir_ / "folders/out/calibration.yaml");
  const MultiCameraCalibration b = ReadCalibrationFile(*dir_ / "videos/out/calibration.yaml");
  for (const char* id : {"left", "right"}) {
    const CalibratedCamera& ca = *a.FindCamera(id);
    const CalibratedCamera& cb = *b.FindCamera(id);
    ASSERT_EQ(ca.intrinsics_sigma.size(), ca.intrinsics.params.size());
    const char* names[] = {"fx", "fy", "cx", "cy"};
    for (int i = 0; i < 4; ++i) {
      const double d = cb.intrinsics.params[i] - ca.intrinsics.params[i];
      std::printf("%s %s: %+.3f px (sigma %.3f)\n", id, names[i], d, ca.intrinsics_sigma[i]);
      // Same photos, the codec's loss only: well inside one σ of either; 1 σ bounds it.
      EXPECT_LT(std::abs(d), ca.intrinsics_sigma[i]) << id << " parameter " << i;
    }
  }
}

std::string ErrorLine(const testing::CommandResult& r) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::size_t at = r.err.rfind("lightcap: ");
  return at == std::string::npos ? r.err : r.err.substr(at, r.err.find('\n', at) - at);
}

TEST(VideoImportErrors, EachIsOneLine) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::string out = " --out " + (dir / "s").string() + " --pattern chessboard:6x9:0.025";
  const std::filesystem::path bad = dir / "bad.mp4";
  { std::ofstream(bad) << "not a video"; }
  std::filesystem::create_directories(dir / "folder");
  EXPECT_EQ(ErrorLine(Lightcap("import" + out + " --camera a " + bad.string())),
            "lightcap: " + bad.string() + ": cannot open the video (not a file OpenCV's FFmpeg backend reads)");
  EXPECT_EQ(ErrorLine(Lightcap("import" + out + " --camera a " + bad.string() + " --camera b " +
                               (dir / "folder").string())),
            "lightcap: import: --camera paths must all be folders (a synchronised set) or all video files, not both");
  EXPECT_EQ(ErrorLine(Lightcap("import" + out + " --camera a " + bad.string() + " --start b 0.5")),
            "lightcap: --start b: no --camera b video is given");
  EXPECT_EQ(ErrorLine(Lightcap("import" + out + " --camera a " + bad.string() + " --start a soon")),
            "lightcap: --start a: expected a number of seconds, got 'soon'");
  EXPECT_EQ(ErrorLine(Lightcap("import" + out + " --camera a " + bad.string() + " --view-interval 0")),
            "lightcap: --view-interval: must be > 0 seconds");
  EXPECT_EQ(ErrorLine(Lightcap("import" + out + " --camera a " + (dir / "folder").string() + " --start a 1")),
            "lightcap: --start: only for video files (--camera ID VIDEO)");
}

}  // namespace
}  // namespace lightcap
