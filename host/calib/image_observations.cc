// Reads images, detects the pattern in each, and assembles a one-camera calibration input.
#include "host/calib/image_observations.h"

#include <opencv2/imgcodecs.hpp>

#include "common/base/error.h"

namespace lightcap::calib {

CalibrationData ObservationsFromImages(const std::vector<std::filesystem::path>& images,
                                       const CalibrationPattern& pattern, const CalibrationModel& model,
                                       const std::string& camera_id, const ImageObservationOptions& options,
                                       std::vector<ImageDetectionRecord>* records,
                                       const std::function<void(int, int)>& progress) {
  CalibrationData data;
  data.cameras.push_back({camera_id, CameraRole::kWitness, model, 0, 0});
  data.object_points = pattern.ObjectPoints();
  if (!(options.sigma_px > 0)) throw InputError("sigma_px must be > 0");
  int done = 0;
  for (const std::filesystem::path& path : images) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw InputError(InputLocation{path.string(), 0, ""}, "cannot read the image: no such file");
    }
    cv::Mat image;
    try {
      image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
      throw InputError(InputLocation{path.string(), 0, ""}, std::string("cannot read the image: ") + e.what());
    }
    if (image.empty())
      throw InputError(InputLocation{path.string(), 0, ""}, "cannot read the image (missing or not an image)");
    CameraToCalibrate& cam = data.cameras[0];
    if (cam.width == 0) {
      cam.width = image.cols;
      cam.height = image.rows;
    } else if (image.cols != cam.width || image.rows != cam.height) {
      throw InputError(InputLocation{path.string(), 0, ""}, "image is " + std::to_string(image.cols) + "x" +
                                                                std::to_string(image.rows) + ", the first was " +
                                                                std::to_string(cam.width) + "x" +
                                                                std::to_string(cam.height) + " (one camera, one size)");
    }
    const PatternDetection d = DetectPattern(image, pattern, options.detector);
    const int view = data.NumViews();
    data.view_names.push_back(path.filename().string());
    if (d.found) {
      PatternObservation o;
      o.camera = 0;
      o.view = view;
      o.image_points = d.image_points;
      o.point_ids = d.point_ids;
      o.sigma_px = options.sigma_px;
      data.observations.push_back(std::move(o));
    }
    if (records) records->push_back({path, d.found, d.method, d.message});
    ++done;
    if (progress) progress(done, static_cast<int>(images.size()));
  }
  return data;
}

}  // namespace lightcap::calib
