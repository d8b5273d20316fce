#include "kobito/tracking/frame_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "kobito/tracking/cv_util.hpp"

namespace kobito::tracking {
namespace {

// Copies a decoded OpenCV image into `out` as grey, checking its size against the camera's.
Result<void> ToGray(const cv::Mat& decoded, const CameraModel& camera, const std::string& where,
                    GrayImage& out) {
  if (decoded.cols != camera.width_px || decoded.rows != camera.height_px)
    return Fail(where, fmt::format("frame is {}x{}, the camera model is {}x{}", decoded.cols,
                                   decoded.rows, camera.width_px, camera.height_px));
  out.width = decoded.cols;
  out.height = decoded.rows;
  out.pixels.resize(size_t(out.width) * out.height);
  cv::Mat view = View(out);
  if (decoded.channels() == 1)
    decoded.convertTo(view, CV_8U);
  else
    cv::cvtColor(decoded, view, decoded.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return {};
}

class VideoFileSource final : public FrameSource {
 public:
  VideoFileSource(std::unique_ptr<cv::VideoCapture> capture, std::string path, CameraModel camera)
      : capture_(std::move(capture)), path_(std::move(path)), camera_(camera) {}

  Result<SourceStatus> Next(Frame& out) override {
    try {
      if (!capture_->read(decoded_)) return SourceStatus::kEnd;
      const double ms = capture_->get(cv::CAP_PROP_POS_MSEC);
      auto gray = ToGray(decoded_, camera_, fmt::format("{}: frame {}", path_, index_), out.image);
      if (!gray) return std::unexpected(gray.error());
      out.index = index_++;
      out.stamp_ns = StampNs(std::llround(ms * 1e6));
      return SourceStatus::kFrame;
    } catch (const cv::Exception& e) {
      return Fail(path_, fmt::format("cannot decode frame {}: {}", index_, e.what()));
    }
  }

 private:
  std::unique_ptr<cv::VideoCapture> capture_;
  std::string path_;
  CameraModel camera_;
  cv::Mat decoded_;
  std::int64_t index_ = 0;
};

class ImageSequenceSource final : public FrameSource {
 public:
  ImageSequenceSource(std::vector<std::filesystem::path> files, CameraModel camera, double fps)
      : files_(std::move(files)), camera_(camera), fps_(fps) {}

  Result<SourceStatus> Next(Frame& out) override {
    if (next_ >= files_.size()) return SourceStatus::kEnd;
    const std::filesystem::path& file = files_[next_];
    cv::Mat decoded;
    try {
      decoded = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception& e) {
      return Fail(file.string(), fmt::format("cannot read the image: {}", e.what()));
    }
    if (decoded.empty()) return Fail(file.string(), "cannot read the image");
    auto gray = ToGray(decoded, camera_, file.string(), out.image);
    if (!gray) return std::unexpected(gray.error());
    out.index = std::int64_t(next_);
    out.stamp_ns = StampNs(std::llround(double(next_) * 1e9 / fps_));
    ++next_;
    return SourceStatus::kFrame;
  }

 private:
  std::vector<std::filesystem::path> files_;
  CameraModel camera_;
  double fps_;
  size_t next_ = 0;
};

}  // namespace

Result<std::vector<std::filesystem::path>> ListImageFiles(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    std::string ext = entry.path().extension().string();
    std::ranges::transform(ext, ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    std::error_code not_a_file;  // a symlink loop in the folder is skipped, not thrown
    if (entry.is_regular_file(not_a_file) &&
        (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".pgm" || ext == ".bmp" ||
         ext == ".tif" || ext == ".tiff"))
      files.push_back(entry.path());
  }
  if (ec) return Fail(dir.string(), fmt::format("cannot list the folder: {}", ec.message()));
  if (files.empty())
    return Fail(dir.string(), "no image files (png, jpg, pgm, bmp, tif) in the folder");
  std::ranges::sort(files);
  return files;
}

SyntheticSource::SyntheticSource(SceneRenderer renderer, const SyntheticSceneDef& scene,
                                 double can_size_m, StampNs start_ns)
    : renderer_(std::move(renderer)), scene_(scene), can_size_m_(can_size_m), start_ns_(start_ns) {}

StampNs SyntheticSource::next_stamp_ns() const {
  return start_ns_ + StampNs(std::llround(double(index_) * 1e9 / scene_.motion.fps));
}

Result<SourceStatus> SyntheticSource::Next(Frame& out) {
  if (end_ && index_ >= *end_) return SourceStatus::kEnd;
  truth_ = ScriptedTruth(scene_.motion, can_size_m_, index_);
  if (can_override_) truth_->T_table_can = *can_override_;
  out.image = renderer_.Render(*truth_, std::uint64_t(index_) * 7919u + scene_.seed);
  out.index = index_;
  out.stamp_ns = next_stamp_ns();
  ++index_;
  return SourceStatus::kFrame;
}

Result<std::unique_ptr<SyntheticSource>> OpenSyntheticSource(const TrackingConfig& def,
                                                             const SyntheticSceneDef& scene,
                                                             glm::dvec2 table_size_m,
                                                             StampNs start_ns) {
  auto renderer = SceneRenderer::Create(def, scene.look, table_size_m);
  if (!renderer) return std::unexpected(renderer.error());
  return std::make_unique<SyntheticSource>(std::move(*renderer), scene, def.can_size_m, start_ns);
}

Result<std::unique_ptr<FrameSource>> OpenFileSource(const std::filesystem::path& path,
                                                    const CameraModel& camera, double fps) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    auto files = ListImageFiles(path);
    if (!files) return std::unexpected(files.error());
    return std::make_unique<ImageSequenceSource>(std::move(*files), camera, fps);
  }
  if (!std::filesystem::is_regular_file(path, ec))
    return Fail(path.string(), "no such file or folder");
  auto capture = std::make_unique<cv::VideoCapture>();
  try {
    if (!capture->open(path.string()))
      return Fail(path.string(), "cannot open as a video (unknown format?)");
  } catch (const cv::Exception& e) {
    return Fail(path.string(), fmt::format("cannot open as a video: {}", e.what()));
  }
  return std::make_unique<VideoFileSource>(std::move(capture), path.string(), camera);
}

}  // namespace kobito::tracking
