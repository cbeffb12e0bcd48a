// lightcap report on the simulated default studio, the whole pipeline at features level (simulate → calibrate →
// handeye → register → estimate, each a process): the page is self-contained, holds every plot as a decodable PNG,
// its floor illuminance matches the truth's within the bound the lights' σs give, and headless Chromium opens it.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "common/io/text_file.h"
#include "host/report/floor_illuminance.h"
#include "host/report/light_report.h"
#include "host/report/report_inputs.h"
#include "tests/testing/test_support.h"

namespace lightcap::report {
namespace {

using lightcap::testing::CommandResult;
constexpr double kDeg = std::numbers::pi / 180.0;

CommandResult RunCli(const std::string& args) {
  return lightcap::testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args);
}

// One session per process, run as a user runs it, then lightcap report.
struct ReportedSession {
  std::filesystem::path dir;
  CommandResult report;
  std::string html;
  ReportedSession() {
    dir = lightcap::testing::ScratchDir() / "session";
    const std::string scenario = (lightcap::testing::SourceDir() / "sim" / "scenarios" / "default.yaml").string();
    const std::string d = dir.string();
    for (const std::string& step :
         {"simulate " + scenario + " --out " + d, "calibrate " + d, "handeye " + d, "register " + d, "estimate " + d}) {
      const CommandResult r = RunCli(step);
      EXPECT_EQ(r.exit_code, 0) << step << "\n" << r.out << r.err;
    }
    report = RunCli("report " + d);
    if (std::filesystem::exists(dir / "out" / kReportFile)) html = ReadTextFile(dir / "out" / kReportFile);
  }
};

const ReportedSession& Session() {
  static const ReportedSession s;
  return s;
}

// The value of attribute `name` in a tag, "" when absent (a plain scan: the src values are megabytes, too long for
// std::regex's recursive matcher).
std::string Attribute(const std::string& tag, const std::string& name) {
  const std::size_t at = tag.find(" " + name + "=\"");
  if (at == std::string::npos) return "";
  const std::size_t begin = at + name.size() + 3, end = tag.find('"', begin);
  return end == std::string::npos ? "" : tag.substr(begin, end - begin);
}

// Every <img …> tag's id and src.
std::map<std::string, std::string> Images(const std::string& html) {
  std::map<std::string, std::string> out;
  for (std::size_t at = html.find("<img "); at != std::string::npos; at = html.find("<img ", at + 1)) {
    const std::size_t end = html.find('>', at);
    if (end == std::string::npos) {
      ADD_FAILURE() << "an unterminated <img";
      break;
    }
    const std::string tag = html.substr(at, end - at);
    EXPECT_FALSE(Attribute(tag, "id").empty()) << tag.substr(0, 80);
    EXPECT_FALSE(Attribute(tag, "src").empty()) << tag.substr(0, 80);
    out[Attribute(tag, "id")] = Attribute(tag, "src");
  }
  return out;
}

// The page without its data: URIs' payloads.
std::string WithoutData(const std::string& html) {
  std::string out;
  std::size_t from = 0;
  const std::string prefix = "data:image/png;base64,";
  for (std::size_t at = html.find(prefix); at != std::string::npos; at = html.find(prefix, from)) {
    out += html.substr(from, at - from) + prefix;
    from = html.find('"', at);
    if (from == std::string::npos) return out;
  }
  return out + html.substr(from);
}

std::vector<unsigned char> DecodeBase64(const std::string& s) {
  std::vector<unsigned char> out;
  unsigned buffer = 0;
  int bits = 0;
  for (char c : s) {
    int v = -1;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    else if (c == '=')
      break;
    else {
      ADD_FAILURE() << "not base64: '" << c << "'";
      return {};
    }
    buffer = (buffer << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((buffer >> bits) & 0xff));
    }
  }
  return out;
}

// The plots the page must hold for this session: the plan views, a fall-off per light, the three maps, and the
// calibration's PNGs (one per camera and the histogram).
std::set<std::string> ExpectedPlots(const std::filesystem::path& dir) {
  std::set<std::string> ids{"plot-top-view", "plot-side-view", "plot-illuminance", "plot-illuminance-truth",
                            "plot-illuminance-difference"};
  for (const char* l : {"L00", "L01", "L02", "L03"}) ids.insert(std::string("plot-falloff-") + l);
  for (const auto& e : std::filesystem::directory_iterator(dir / "out" / "calibration_report"))
    if (e.path().extension() == ".png") ids.insert("plot-calibration-" + e.path().stem().string());
  return ids;
}

TEST(Report, BadInputIsOneLine) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const CommandResult r = RunCli("report " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "lightcap: " + (dir / "out" / "lights.json").string() +
                       ": no lights (run lightcap estimate SESSION first)\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / kReportFile));
}

// Self-contained: no script, no link to anything, every src a PNG data: URI; no NaN or Inf in the text; every
// expected plot there, decoding (OpenCV) to an image of plot size (200–2000 px a side).
TEST(Report, PageIsSelfContainedAndHoldsEveryPlot) {
  const ReportedSession& s = Session();
  ASSERT_EQ(s.report.exit_code, 0) << s.report.out << s.report.err;
  ASSERT_FALSE(s.html.empty());
  std::printf("%s", s.report.out.c_str());
  EXPECT_NE(s.report.out.find("4 lights drawn (0 not ok, listed)"), std::string::npos) << s.report.out;
  EXPECT_EQ(s.html.find("http:"), std::string::npos);
  EXPECT_EQ(s.html.find("https:"), std::string::npos);
  EXPECT_EQ(s.html.find("<script"), std::string::npos);
  EXPECT_EQ(s.html.find("<link"), std::string::npos);
  EXPECT_EQ(s.html.find("url("), std::string::npos);
  const std::string text = WithoutData(s.html);
  EXPECT_LT(text.size(), 100000u);
  EXPECT_FALSE(std::regex_search(text, std::regex("\\b(nan|inf|infinity)\\b", std::regex::icase)));
  // Every src="…" (img or anything else) is a PNG data: URI.
  int srcs = 0;
  for (std::size_t at = text.find("src="); at != std::string::npos; at = text.find("src=", at + 1), ++srcs)
    EXPECT_EQ(text.compare(at, 27, "src=\"data:image/png;base64,"), 0) << text.substr(at, 40);
  EXPECT_GT(srcs, 0);
  const std::map<std::string, std::string> images = Images(s.html);
  const std::set<std::string> expected = ExpectedPlots(s.dir);
  EXPECT_EQ(expected.size(), 5u + 4u + 8u) << "7 cameras' residuals and the histogram";
  for (const std::string& id : expected) {
    const auto it = images.find(id);
    if (it == images.end()) {
      ADD_FAILURE() << "no plot " << id;
      continue;
    }
    const std::string prefix = "data:image/png;base64,";
    ASSERT_EQ(it->second.rfind(prefix, 0), 0u) << id;
    const std::vector<unsigned char> png = DecodeBase64(it->second.substr(prefix.size()));
    const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << id << " does not decode as an image";
    EXPECT_GE(std::min(image.cols, image.rows), 200) << id;
    EXPECT_LE(std::max(image.cols, image.rows), 2000) << id;
    // Not blank: a plot has ink.
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(grey < 200), 500) << id;
  }
  EXPECT_EQ(images.size(), expected.size());
  // The tables: per camera an RMS; the paper's table with every lamp.
  for (const char* cam : {"principal", ">w0<", ">w5<"}) EXPECT_NE(s.html.find(cam), std::string::npos) << cam;
  for (const char* lamp : {">key<", ">fill<", ">back<", ">kicker<"}) EXPECT_NE(s.html.find(lamp), std::string::npos);
  EXPECT_NE(s.html.find("Found 4 of 4 lamps, 0 missed, 0 false lights"), std::string::npos);
  // The lights first, the calibration underneath them last (docs/report.md "What the page holds").
  std::vector<std::size_t> at;
  for (const char* id : {"lights", "plan", "falloff", "illuminance", "render-check", "calibration"}) {
    at.push_back(s.html.find(std::string("<h2 id=\"") + id + "\""));
    EXPECT_NE(at.back(), std::string::npos) << id;
  }
  EXPECT_TRUE(std::is_sorted(at.begin(), at.end())) << "sections out of order";
}

// The illuminance the maps show, from the estimated lights and from the true lamps, over the lit floor. The bound
// comes from the lights' own σs: each light's k2 (φ0 fixed), cut-off φ0 (k2 fixed), direction (σ/√2 about each of
// two tangent axes: lights.json gives √trace only) and position (its covariance's principal axes) moved by one σ,
// the map recomputed; σ_E² per cell = Σ of the squared changes (first order, parameters independent). If the
// errors are what the σs say, E[RMS²] = mean of (σ_E/E)² =: predicted²; RMS² is a Gaussian quadratic form, whose tail
// beyond 16× its mean is at most χ²₁'s (6·10⁻⁵): so RMS ≤ 4 × predicted, the project's 4σ.
TEST(Report, FloorIlluminanceMatchesTheTruthWithinTheLightsSigmas) {
  const ReportedSession& s = Session();
  ASSERT_EQ(s.report.exit_code, 0) << s.report.err;
  const ReportInputs in = ReadReportInputs(s.dir, s.dir / "out" / "lights.json");
  const LightReport page = BuildLightReport(in);
  ASSERT_TRUE(page.vs_truth.has_value());
  const MapDifference& d = *page.vs_truth;
  const FloorGrid& g = page.grid;
  EXPECT_NEAR(g.cell_m, 0.02, 1e-12) << "2 cm cells";
  EXPECT_GT(g.Width(), 6.0);  // the 6 m × 5 m set and its cameras
  EXPECT_GT(g.Height(), 5.0);
  const std::vector<SpotLight> est = in.EstimatedSpots();
  ASSERT_EQ(est.size(), 4u);
  const cv::Mat base = FloorIlluminance(est, g);
  cv::Mat var(base.size(), CV_64F, cv::Scalar(0));
  const auto add = [&](std::vector<SpotLight> moved) {
    const cv::Mat delta = FloorIlluminance(moved, g) - base;
    var += delta.mul(delta);
  };
  for (std::size_t j = 0; j < est.size(); ++j) {
    const ReportLight* light = nullptr;
    for (const ReportLight& l : in.lights)
      if (l.record.id == est[j].id) light = &l;
    ASSERT_NE(light, nullptr);
    ASSERT_TRUE(light->record.k2_sigma && light->cutoff_sigma_deg && light->record.direction_sigma_deg &&
                light->position_covariance_m2);
    const SpotLight& l = est[j];
    const double cutoff = std::sqrt(-l.k2 / l.k1);
    std::vector<SpotLight> m = est;
    m[j].k2 = l.k2 + *light->record.k2_sigma;
    m[j].k1 = -m[j].k2 / (cutoff * cutoff);
    add(m);
    m = est;
    const double c2 = cutoff + *light->cutoff_sigma_deg * kDeg;
    m[j].k1 = -l.k2 / (c2 * c2);
    add(m);
    const Eigen::Vector3d helper =
        std::abs(l.direction.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d u = l.direction.cross(helper).normalized(), v = l.direction.cross(u);
    const double dir_sigma = *light->record.direction_sigma_deg * kDeg / std::sqrt(2.0);
    for (const Eigen::Vector3d& t : {u, v}) {
      m = est;
      m[j].direction = (l.direction + dir_sigma * t).normalized();
      add(m);
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(*light->position_covariance_m2);
    for (int k = 0; k < 3; ++k) {
      m = est;
      m[j].position_m += std::sqrt(std::max(0.0, es.eigenvalues()(k))) * es.eigenvectors().col(k);
      add(m);
    }
  }
  double sum = 0.0;
  int cells = 0;
  for (int r = 0; r < base.rows; ++r)
    for (int c = 0; c < base.cols; ++c)
      if (d.lit.at<uchar>(r, c)) {
        sum += var.at<double>(r, c) / (base.at<double>(r, c) * base.at<double>(r, c));
        ++cells;
      }
  ASSERT_GT(cells, 1000);
  const double predicted = std::sqrt(sum / cells);
  std::printf(
      "floor illuminance, estimated vs true over %d lit cells: RMS %.3f %%, max %.3f %% (max %.3f %% of the "
      "peak anywhere); predicted from the sigmas: RMS %.3f %% (bound 4x: %.3f %%)\n",
      d.cells, 100 * d.rms_relative, 100 * d.max_abs_relative, 100 * d.max_abs_of_peak, 100 * predicted,
      400 * predicted);
  EXPECT_EQ(cells, d.cells);
  EXPECT_LE(d.rms_relative, 4 * predicted);
  EXPECT_GT(d.rms_relative, 0.0) << "the estimate is not the truth: a zero difference means the maps are the same";
  // The page states the same figures.
  char summary[96];
  std::snprintf(summary, sizeof(summary), "RMS %.3f %%, max %.3f %%", 100 * d.rms_relative, 100 * d.max_abs_relative);
  EXPECT_NE(s.html.find(summary), std::string::npos) << summary;
}

// A light that is not ok (as lightcap estimate writes a degenerate one: nulls for what it could not determine) is
// listed with its problem and drawn nowhere; the page still has no NaN and the command still exits 0.
TEST(Report, LightsThatAreNotOkAreListedNotDrawn) {
  const ReportedSession& s = Session();
  ASSERT_EQ(s.report.exit_code, 0) << s.report.err;
  nlohmann::json j = nlohmann::json::parse(ReadTextFile(s.dir / "out" / "lights.json"));
  nlohmann::json& l = j["lights"][3];
  l["status"] = "degenerate";
  l["problems"] = {"seen by probes that all lie on one line"};
  for (const char* key : {"position_m", "position_sigma_m", "position_covariance_m2", "direction", "k1", "k2",
                          "cutoff_half_angle_deg", "beam_angle_deg"})
    l[key] = nullptr;
  // Beside the session, not ScratchDir(): when this test made the session, ScratchDir() would empty its folder.
  const std::filesystem::path dir = s.dir.parent_path() / "not_ok";
  std::filesystem::create_directories(dir);
  WriteTextFileAtomically(dir / "lights.json", j.dump(2));
  const CommandResult r = RunCli("report " + s.dir.string() + " --lights " + (dir / "lights.json").string() +
                                 " --out " + (dir / "report.html").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 lights drawn (1 not ok, listed)"), std::string::npos) << r.out;
  const std::string html = ReadTextFile(dir / "report.html");
  const std::map<std::string, std::string> images = Images(html);
  EXPECT_EQ(images.count("plot-falloff-L02"), 1u);
  EXPECT_EQ(images.count("plot-falloff-L03"), 0u);
  EXPECT_NE(html.find("<li>L03 (degenerate): seen by probes that all lie on one line</li>"), std::string::npos);
  EXPECT_FALSE(std::regex_search(WithoutData(html), std::regex("\\b(nan|inf|infinity)\\b", std::regex::icase)));
}

// Headless Chromium (Debian's chromium) opens the page: exit 0, the DOM it dumps has the title and every image; and
// a copy with a check script appended (the page itself has none) reports every image decoded by the browser.
TEST(Report, OpensInHeadlessChromium) {
  const ReportedSession& s = Session();
  ASSERT_EQ(s.report.exit_code, 0) << s.report.err;
  const CommandResult which = lightcap::testing::RunCommand("command -v chromium");
  ASSERT_EQ(which.exit_code, 0) << "no chromium: install Debian's chromium (scripts/deps.sh does)";
  const std::string flags =
      "--headless=new --no-sandbox --disable-gpu --virtual-time-budget=10000 "
      "--user-data-dir=" +
      (s.dir.parent_path() / "chromium-profile").string();  // not ScratchDir(): it would empty the session's folder
  const std::filesystem::path page = std::filesystem::absolute(s.dir / "out" / kReportFile);
  CommandResult r = lightcap::testing::RunCommand("timeout 120 chromium " + flags + " --dump-dom 'file://" +
                                                  page.string() + "' 2>/dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.out.substr(0, 400);
  const std::smatch title = [&] {
    std::smatch m;
    std::regex_search(r.out, m, std::regex("<title>([^<]*)</title>"));
    return m;
  }();
  ASSERT_FALSE(title.empty()) << r.out.substr(0, 400);
  EXPECT_EQ(title[1].str(), "lightcap report: default-studio");
  const std::map<std::string, std::string> images = Images(s.html);
  ASSERT_FALSE(images.empty());
  for (const auto& [id, src] : images)
    EXPECT_NE(r.out.find("id=\"" + id + "\""), std::string::npos) << id << " is not in Chromium's DOM";

  std::string checked = s.html;
  const std::string script =
      "<script>window.addEventListener('load',()=>{const a=[...document.images];"
      "const ok=a.filter(i=>i.complete&&i.naturalWidth>0).length;"
      "document.title='images decoded: '+ok+' of '+a.length;});</script>";
  checked.insert(checked.rfind("</body>"), script);
  const std::filesystem::path copy = std::filesystem::absolute(s.dir / "out" / "report_check.html");
  WriteTextFileAtomically(copy, checked);
  r = lightcap::testing::RunCommand("timeout 120 chromium " + flags + " --dump-dom 'file://" + copy.string() +
                                    "' 2>/dev/null");
  ASSERT_EQ(r.exit_code, 0);
  const std::string n = std::to_string(images.size());
  EXPECT_NE(r.out.find("<title>images decoded: " + n + " of " + n + "</title>"), std::string::npos)
      << r.out.substr(0, 300);
}

}  // namespace
}  // namespace lightcap::report
