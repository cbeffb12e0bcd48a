// lightcap import: synchronised image folders and OpenCV multiview detection files → a session folder.
#include "host/import/session_import.h"

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "common/base/error.h"
#include "common/io/filestorage_reader.h"
#include "common/session/session_folder.h"
#include "common/session/session_log.h"
#include "common/studio/studio_yaml.h"
#include "common/wire/envelope.h"
#include "common/wire/pattern_wire.h"

namespace lightcap::import {

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

std::string PatternText(const CalibrationPattern& p) {
  return PatternSizeText(p.rows, p.cols) +
         (p.kind == PatternKind::kChessboard ? std::string(" chessboard") : std::string(" asymmetric circles"));
}

bool IsImageFile(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff";
}

InputError FileError(const std::filesystem::path& file, const std::string& problem) {
  return InputError(InputLocation{file.string(), 0, ""}, problem);
}

namespace {

// Detects the pattern in every image of one camera.
ImportedCamera DetectFolder(const std::string& id, const std::filesystem::path& folder,
                            const std::vector<std::filesystem::path>& images, const CalibrationPattern& pattern,
                            const ImportProgress& progress, const PatternDetectorOptions& options) {
  ImportedCamera cam;
  cam.id = id;
  cam.source = folder;
  cam.first_file = images.front();
  int found = 0;
  for (std::size_t k = 0; k < images.size(); ++k) {
    const cv::Mat image = cv::imread(images[k].string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) throw FileError(images[k], "cannot read the image (not a PNG/JPEG/TIFF that OpenCV decodes)");
    if (k == 0) {
      cam.width = image.cols;
      cam.height = image.rows;
    } else if (image.cols != cam.width || image.rows != cam.height) {
      throw FileError(images[k], "image is " + SizeText(image.cols, image.rows) + ", the camera's first image is " +
                                     SizeText(cam.width, cam.height));
    }
    cam.views.push_back(DetectPattern(image, pattern, options));
    found += cam.views.back().found;
    if (progress) progress(id, static_cast<int>(k) + 1, static_cast<int>(images.size()), found);
  }
  return cam;
}

v1::Envelope MakeEnvelope(const std::string& unit, uint64_t sequence, int64_t time_ns) {
  v1::Envelope env;
  v1::Header* h = env.mutable_header();
  h->set_schema_version(wire::kSchemaVersion);
  h->set_unit_id(unit);
  // Deterministic boot id per unit (no randomness: the same input gives the same session); non-zero.
  h->set_boot_id(std::hash<std::string>{}(unit) | 1u);
  h->set_sequence(sequence);
  h->set_capture_timestamp_ns(time_ns);
  h->set_send_timestamp_ns(time_ns);
  return env;
}

v1::SessionRecord EnvelopeRecord(v1::Envelope env) {
  std::string why;
  if (wire::ValidateEnvelope(env, &why) != wire::DecodeStatus::kOk)
    throw std::logic_error("import made an envelope serve would refuse: " + why);
  v1::SessionRecord r;
  r.set_host_timestamp_ns(env.header().capture_timestamp_ns());
  *r.mutable_envelope() = std::move(env);
  return r;
}

v1::SessionRecord PhaseRecord(bool begin, int64_t time_ns) {
  v1::SessionRecord r;
  r.set_host_timestamp_ns(time_ns);
  r.mutable_phase()->set_phase(v1::PHASE_CALIBRATION);
  r.mutable_phase()->set_begin(begin);
  return r;
}

void FillFeatures(const ImportedCamera& cam, int view, const CalibrationPattern& pattern, v1::FeatureFrame* f) {
  f->set_frame_index(static_cast<uint64_t>(view));
  f->mutable_image_size()->set_width(static_cast<uint32_t>(cam.width));
  f->mutable_image_size()->set_height(static_cast<uint32_t>(cam.height));
  const PatternDetection& d = cam.views[static_cast<std::size_t>(view)];
  if (!d.found) return;
  wire::ToWirePattern(pattern, d, f->mutable_pattern());
}

// The frame index of a node named frame_<digits>; nullopt for another name or an index beyond int.
std::optional<int> FrameIndex(const std::string& key) {
  if (key.rfind("frame_", 0) != 0 || key.size() == 6) return std::nullopt;
  int index = 0;
  const char* first = key.data() + 6;
  const char* last = key.data() + key.size();
  const auto [end, ec] = std::from_chars(first, last, index);
  if (ec != std::errc() || end != last || index < 0) return std::nullopt;
  return index;
}

// One camera's frames of an OpenCV multiview file: frame index → points. The file is opened and its matrices read
// the way calibration files are (common/io/filestorage_reader.h: shapes OpenCV's parsers cannot take are refused
// first, a matrix's size is checked before OpenCV allocates it).
std::map<int, std::vector<Eigen::Vector2d>> ReadMultiviewFileUnguarded(const std::filesystem::path& file,
                                                                       const CalibrationPattern& pattern) {
  const cv::FileStorage fs = OpenFileStorageForReading(file);
  const cv::FileNode root = fs.root();
  if (!root.isMap()) throw FileError(file, "the top level must be a map of frame_<i> nodes");
  std::map<int, std::vector<Eigen::Vector2d>> frames;
  const int n = pattern.rows * pattern.cols;
  for (const std::string& key : root.keys()) {
    const std::optional<int> index = FrameIndex(key);
    if (!index) continue;
    if (frames.count(*index)) throw FileError(file, key + ": the frame appears twice");
    cv::Mat m = ReadFileStorageMatrix(root[key], file.string(), key);
    m = m.reshape(1, 1);
    if (static_cast<int>(m.total()) != 2 * n) {
      throw FileError(file, key + ": " + std::to_string(m.total() / 2) + " points, the " + PatternText(pattern) +
                                " pattern has " + std::to_string(n));
    }
    std::vector<Eigen::Vector2d> points;
    for (int i = 0; i < n; ++i) points.emplace_back(m.at<double>(2 * i), m.at<double>(2 * i + 1));
    frames[*index] = std::move(points);
  }
  if (frames.empty()) throw FileError(file, "no frame_<i> node: not an OpenCV multiview detection file");
  return frames;
}

// The same; what OpenCV's node accessors still throw becomes an input error naming the file.
std::map<int, std::vector<Eigen::Vector2d>> ReadMultiviewFile(const std::filesystem::path& file,
                                                              const CalibrationPattern& pattern) {
  try {
    return ReadMultiviewFileUnguarded(file, pattern);
  } catch (const cv::Exception& e) {
    throw FileError(file, "FileStorage could not read a node (damaged file?): " + e.err);
  } catch (const std::length_error&) {
    throw FileError(file, "FileStorage could not read a node: a stored length is out of range (damaged file?)");
  }
}

}  // namespace

int ImportedCamera::NumFound() const {
  return static_cast<int>(std::count_if(views.begin(), views.end(), [](const PatternDetection& d) { return d.found; }));
}

std::vector<std::filesystem::path> ListImages(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) throw FileError(folder, "not a folder");
  std::vector<std::filesystem::path> images;
  for (const std::filesystem::directory_entry& e : std::filesystem::directory_iterator(folder, ec)) {
    if (e.is_regular_file(ec) && IsImageFile(e.path())) images.push_back(e.path());
  }
  if (ec) throw FileError(folder, "cannot list the folder: " + ec.message());
  if (images.empty()) throw FileError(folder, "no PNG/JPEG/TIFF image in the folder");
  std::sort(images.begin(), images.end(),
            [](const auto& a, const auto& b) { return a.filename().string() < b.filename().string(); });
  return images;
}

std::vector<ImportedCamera> DetectSynchronisedFolders(const CameraSources& folders, const CalibrationPattern& pattern,
                                                      const ImportProgress& progress,
                                                      const PatternDetectorOptions& options) {
  std::vector<std::vector<std::filesystem::path>> images;
  for (const auto& [id, folder] : folders) images.push_back(ListImages(folder));
  for (std::size_t c = 1; c < folders.size(); ++c) {
    if (images[c].size() == images[0].size()) continue;
    throw InputError("cameras with different frame counts in a synchronised set: " + folders[0].first + " has " +
                     std::to_string(images[0].size()) + " images (" + folders[0].second.string() + "), " +
                     folders[c].first + " has " + std::to_string(images[c].size()) + " (" + folders[c].second.string() +
                     ")");
  }
  std::vector<ImportedCamera> cameras;
  for (std::size_t c = 0; c < folders.size(); ++c)
    cameras.push_back(DetectFolder(folders[c].first, folders[c].second, images[c], pattern, progress, options));
  return cameras;
}

std::vector<ImportedCamera> ReadOpenCvMultiview(const CameraSources& files, const CalibrationPattern& pattern,
                                                int width, int height) {
  std::vector<std::map<int, std::vector<Eigen::Vector2d>>> frames;
  std::set<int> indices;
  for (const auto& [id, file] : files) {
    frames.push_back(ReadMultiviewFile(file, pattern));
    for (const auto& [i, points] : frames.back()) indices.insert(i);
  }
  std::vector<ImportedCamera> cameras;
  for (std::size_t c = 0; c < files.size(); ++c) {
    ImportedCamera cam;
    cam.id = files[c].first;
    cam.source = cam.first_file = files[c].second;
    cam.width = width;
    cam.height = height;
    for (int i : indices) {
      PatternDetection d;
      const auto it = frames[c].find(i);
      if (it != frames[c].end()) {
        d.found = true;
        d.image_points = it->second;
        for (std::size_t k = 0; k < d.image_points.size(); ++k) d.point_ids.push_back(static_cast<int>(k));
      }
      cam.views.push_back(std::move(d));
    }
    cameras.push_back(std::move(cam));
  }
  return cameras;
}

void RequirePatternFound(const std::vector<ImportedCamera>& cameras, const CalibrationPattern& pattern) {
  std::string counts;
  const ImportedCamera* never = nullptr;
  for (const ImportedCamera& c : cameras) {
    counts += (counts.empty() ? "" : ", ") + c.id + " " + std::to_string(c.NumFound()) + " of " +
              std::to_string(c.views.size());
    if (never == nullptr && c.NumFound() == 0) never = &c;
  }
  if (never == nullptr) return;
  throw FileError(never->source, "the " + PatternText(pattern) + " was never found in camera " + never->id + "'s " +
                                     std::to_string(never->views.size()) +
                                     " images (pattern found per camera: " + counts + ")");
}

Studio BuildStudio(const std::vector<ImportedCamera>& cameras, const CalibrationPattern& pattern,
                   const CameraModel& model) {
  Studio studio;
  studio.name = "imported";
  studio.pattern = pattern;
  for (const ImportedCamera& c : cameras) {
    if (c.width <= 0 || c.height <= 0)
      throw FileError(c.source, "the file states no image size: give --size WIDTHxHEIGHT or --studio");
    StudioCamera cam;
    cam.id = c.id;
    cam.role = CameraRole::kWitness;
    cam.intrinsics.model = model;
    cam.intrinsics.width = c.width;
    cam.intrinsics.height = c.height;
    studio.cameras.push_back(std::move(cam));
  }
  if (const std::optional<StudioProblem> p = FindStudioProblem(studio))
    throw InputError("the studio built from the options: " + p->field + ": " + p->problem);
  return studio;
}

void MatchStudio(const Studio& studio, const std::filesystem::path& studio_file, std::vector<ImportedCamera>* cameras) {
  for (ImportedCamera& c : *cameras) {
    const StudioCamera* cam = studio.FindCamera(c.id);
    if (cam == nullptr || cam->role == CameraRole::kProbe) {
      throw FileError(studio_file, "camera '" + c.id + "' (" + c.source.string() + ") is not a witness or " +
                                       "principal camera of the studio");
    }
    const int w = cam->intrinsics.width, h = cam->intrinsics.height;
    if (c.width == 0 && c.height == 0) {
      c.width = w;
      c.height = h;
    } else if (c.width != w || c.height != h) {
      throw FileError(c.first_file, "image is " + SizeText(c.width, c.height) + ", " + studio_file.filename().string() +
                                        " says camera " + c.id + " is " + SizeText(w, h));
    }
  }
}

ImportSummary WriteImportedSession(const std::filesystem::path& out, const Studio& studio,
                                   const std::vector<ImportedCamera>& cameras, bool replace_existing,
                                   const std::vector<int64_t>& view_times_ns) {
  if (cameras.empty()) throw InputError("import: no camera given (--camera ID FOLDER or --opencv-multiview ID FILE)");
  const session::SessionPaths paths(out);
  session::PrepareSessionFolder(out, replace_existing);
  session::SessionInfo info;
  info.kind = session::SessionKind::kLive;
  info.name = studio.name.empty() ? out.filename().string() : studio.name;
  info.lightcap_version = LIGHTCAP_VERSION;
  session::WriteSessionInfo(info, paths.SessionYaml());
  SaveStudio(studio, paths.StudioYaml());

  constexpr int64_t kSecond = 1'000'000'000;
  ImportSummary summary;
  summary.views = static_cast<int>(cameras.front().views.size());
  session::SessionLogWriter log(paths.FeaturesLog(), wire::FsyncPolicy{0, 0});
  std::vector<uint64_t> sequence(cameras.size(), 0);
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    v1::Envelope env = MakeEnvelope(cameras[c].id, ++sequence[c], 0);
    v1::UnitHello* hello = env.mutable_hello();
    hello->set_camera_id(cameras[c].id);
    hello->set_software_version(LIGHTCAP_VERSION);
    hello->set_source_kind("files");
    hello->set_source_detail(cameras[c].source.string());
    hello->mutable_image_size()->set_width(static_cast<uint32_t>(cameras[c].width));
    hello->mutable_image_size()->set_height(static_cast<uint32_t>(cameras[c].height));
    hello->set_mode(v1::MODE_CALIBRATION);
    log.Append(EnvelopeRecord(std::move(env)));
  }
  log.Append(PhaseRecord(true, kSecond / 2));
  const auto time_of = [&](int v) {
    return view_times_ns.empty() ? (v + 1) * kSecond : view_times_ns[static_cast<std::size_t>(v)] + kSecond;
  };
  for (int v = 0; v < summary.views; ++v) {
    const int64_t t = time_of(v);
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      if (!cameras[c].HasFrame(static_cast<std::size_t>(v))) continue;
      v1::Envelope env = MakeEnvelope(cameras[c].id, ++sequence[c], t);
      FillFeatures(cameras[c], v, studio.pattern, env.mutable_features());
      summary.detections += env.features().has_pattern();
      log.Append(EnvelopeRecord(std::move(env)));
    }
  }
  log.Append(PhaseRecord(false, summary.views == 0 ? kSecond : time_of(summary.views - 1) + kSecond));
  log.Close();
  summary.records = log.records_written();
  return summary;
}

}  // namespace lightcap::import
