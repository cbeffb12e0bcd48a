// lightcap import as a process: each bad input of docs/import.md "Errors" gives exit code 2 and its one line.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

testing::CommandResult Import(const std::string& args) {
  return testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " import " + args);
}

// The lines of `err` that are messages ("lightcap: …"); the progress lines are not.
std::vector<std::string> MessageLines(const std::string& err) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at < err.size()) {
    const std::size_t end = err.find('\n', at);
    const std::string line = err.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (line.rfind("lightcap: ", 0) == 0) out.push_back(line);
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return out;
}

// `count` grey 64x48 PNGs (no pattern in them) in a new folder dir/name.
std::filesystem::path BlankFolder(const std::filesystem::path& dir, const std::string& name, int count) {
  const std::filesystem::path folder = dir / name;
  std::filesystem::create_directories(folder);
  const cv::Mat grey(48, 64, CV_8UC1, cv::Scalar(128));
  for (int i = 0; i < count; ++i) cv::imwrite((folder / ("img" + std::to_string(i) + ".png")).string(), grey);
  return folder;
}

void ExpectOneLine(const testing::CommandResult& r, const std::string& line) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::vector<std::string> messages = MessageLines(r.err);
  ASSERT_EQ(messages.size(), 1u) << r.err;
  EXPECT_EQ(messages[0], "lightcap: " + line);
  EXPECT_EQ(r.err.back(), '\n');
}

TEST(ImportErrors, UnreadableImageNamesTheFile) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::filesystem::path a = BlankFolder(dir, "a", 1);
  { std::ofstream(a / "img1.png") << "not a png"; }
  const testing::CommandResult r =
      Import("--out " + (dir / "s").string() + " --pattern chessboard:6x9:0.025 --camera a " + a.string());
  ExpectOneLine(r, (a / "img1.png").string() + ": cannot read the image (not a PNG/JPEG/TIFF that OpenCV decodes)");
  EXPECT_FALSE(std::filesystem::exists(dir / "s"));
}

TEST(ImportErrors, UnknownModelNamesTheKnownOnes) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::filesystem::path a = BlankFolder(dir, "a", 1);
  const testing::CommandResult r = Import("--out " + (dir / "s").string() +
                                          " --pattern chessboard:6x9:0.025 --model rational --camera a " + a.string());
  ExpectOneLine(r, "--model: expected pinhole, fisheye or one of pinhole_brown_conrady, kannala_brandt, "
                   "pinhole_rational, got 'rational'");
  EXPECT_FALSE(std::filesystem::exists(dir / "s"));
}

TEST(ImportErrors, ImagesOfOneCameraWithDifferentSizes) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::filesystem::path a = BlankFolder(dir, "a", 1);
  cv::imwrite((a / "img1.png").string(), cv::Mat(24, 32, CV_8UC1, cv::Scalar(128)));
  const testing::CommandResult r =
      Import("--out " + (dir / "s").string() + " --pattern chessboard:6x9:0.025 --camera a " + a.string());
  ExpectOneLine(r, (a / "img1.png").string() + ": image is 32x24, the camera's first image is 64x48");
}

TEST(ImportErrors, FolderWithoutImages) {
  const std::filesystem::path dir = testing::ScratchDir();
  std::filesystem::create_directories(dir / "empty");
  { std::ofstream(dir / "empty" / "notes.txt") << "no images here\n"; }
  const testing::CommandResult r = Import("--out " + (dir / "s").string() +
                                          " --pattern chessboard:6x9:0.025 --camera a " + (dir / "empty").string());
  ExpectOneLine(r, (dir / "empty").string() + ": no PNG/JPEG/TIFF image in the folder");
}

TEST(ImportErrors, DifferentFrameCountsInASynchronisedSet) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::filesystem::path a = BlankFolder(dir, "a", 3), b = BlankFolder(dir, "b", 2);
  const testing::CommandResult r =
      Import("--out " + (dir / "s").string() + " --pattern chessboard:6x9:0.025 --camera left " + a.string() +
             " --camera right " + b.string());
  ExpectOneLine(r, "cameras with different frame counts in a synchronised set: left has 3 images (" + a.string() +
                       "), right has 2 (" + b.string() + ")");
}

TEST(ImportErrors, PatternNeverFoundGivesTheCountPerCamera) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::filesystem::path a = BlankFolder(dir, "a", 2), b = BlankFolder(dir, "b", 2);
  const testing::CommandResult r =
      Import("--out " + (dir / "s").string() + " --pattern chessboard:6x9:0.025 --camera left " + a.string() +
             " --camera right " + b.string());
  ExpectOneLine(r, a.string() + ": the 6x9 chessboard was never found in camera left's 2 images (pattern found " +
                       "per camera: left 0 of 2, right 0 of 2)");
  EXPECT_NE(r.out.find("left: pattern found in 0 of 2 images\nright: pattern found in 0 of 2 images\n"),
            std::string::npos)
      << r.out;
}

// A detection file without a frame node, in each form OpenCV's FileStorage writes (file name, text).
struct FramelessFile {
  const char* name;
  const char* text;
};

class ImportErrorsFrameless : public ::testing::TestWithParam<FramelessFile> {};

TEST_P(ImportErrorsFrameless, DetectionFileWithoutFramesIsNamed) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::filesystem::path file = dir / GetParam().name;
  { std::ofstream(file) << GetParam().text; }
  const testing::CommandResult r =
      Import("--out " + (dir / "s").string() +
             " --pattern acircles:11x8:0.04 --size 1920x1080 --opencv-multiview cam_0 " + file.string());
  ExpectOneLine(r, file.string() + ": no frame_<i> node: not an OpenCV multiview detection file");
}

INSTANTIATE_TEST_SUITE_P(ImportErrors, ImportErrorsFrameless,
                         ::testing::Values(FramelessFile{"cam_0.json", "{\n    \"camera\": \"cam_0\",\n    \"size\": 3\n}\n"},
                                           FramelessFile{"cam_0.yaml", "%YAML:1.0\n---\ncamera: cam_0\n"}),
                         [](const ::testing::TestParamInfo<FramelessFile>& param_info) {
                           return std::string(param_info.param.name).substr(6);  // "json" / "yaml"
                         });

TEST(ImportErrors, FrameWithTheWrongPointCount) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::filesystem::path json = dir / "cam_0.json";
  {
    cv::FileStorage fs(json.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_JSON);
    fs << "frame_3" << cv::Mat(80, 1, CV_32F, cv::Scalar(5.0f));
  }
  const testing::CommandResult r =
      Import("--out " + (dir / "s").string() +
             " --pattern acircles:11x8:0.04 --size 1920x1080 --opencv-multiview cam_0 " + json.string());
  ExpectOneLine(r, json.string() + ": frame_3: 40 points, the 11x8 asymmetric circles pattern has 88");
}

TEST(ImportErrors, DetectionFilesNeedAnImageSize) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::filesystem::path json = dir / "cam_0.json";
  {
    cv::FileStorage fs(json.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_JSON);
    fs << "frame_0" << cv::Mat(176, 1, CV_32F, cv::Scalar(5.0f));
  }
  const testing::CommandResult r = Import("--out " + (dir / "s").string() +
                                          " --pattern acircles:11x8:0.04 --opencv-multiview cam_0 " + json.string());
  ExpectOneLine(r, json.string() + ": the file states no image size: give --size WIDTHxHEIGHT or --studio");
}

// A studio for two 640x480 pinhole cameras and OpenCV's 9x6 chessboard (docs/import.md's example).
std::filesystem::path StereoStudio(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "stereo.yaml";
  std::ofstream(path) << "format: lightcap.studio/1\nname: stereo\ncameras:\n"
                         "  - {id: left, role: witness, intrinsics: {model: pinhole_brown_conrady, image_width: 640, "
                         "image_height: 480}}\n"
                         "  - {id: right, role: witness, intrinsics: {model: pinhole_brown_conrady, image_width: 640, "
                         "image_height: 480}}\n"
                         "pattern: {kind: chessboard, rows: 6, cols: 9, spacing_m: 0.025}\n";
  return path;
}

TEST(ImportErrors, ImageSizeThatDisagreesWithTheStudio) {
  const std::filesystem::path dir = testing::ScratchDir();
  // The size check comes after detection (a folder without the pattern stops earlier): a detection file with
  // --size stands in for a folder of 1920x1080 images.
  const std::filesystem::path json = dir / "left.json";
  {
    cv::FileStorage fs(json.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_JSON);
    fs << "frame_0" << cv::Mat(108, 1, CV_32F, cv::Scalar(5.0f));
  }
  const testing::CommandResult r = Import("--out " + (dir / "s").string() + " --studio " + StereoStudio(dir).string() +
                                          " --size 1920x1080 --opencv-multiview left " + json.string());
  ExpectOneLine(r, json.string() + ": image is 1920x1080, stereo.yaml says camera left is 640x480");
}

TEST(ImportErrors, CameraThatIsNotInTheStudio) {
  const std::filesystem::path dir = testing::ScratchDir();
  const std::filesystem::path json = dir / "cam_9.json";
  {
    cv::FileStorage fs(json.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_JSON);
    fs << "frame_0" << cv::Mat(108, 1, CV_32F, cv::Scalar(5.0f));
  }
  const std::filesystem::path studio = StereoStudio(dir);
  const testing::CommandResult r = Import("--out " + (dir / "s").string() + " --studio " + studio.string() +
                                          " --opencv-multiview cam_9 " + json.string());
  ExpectOneLine(r, studio.string() + ": camera 'cam_9' (" + json.string() +
                       ") is not a witness or principal camera of the studio");
}

}  // namespace
}  // namespace lightcap
