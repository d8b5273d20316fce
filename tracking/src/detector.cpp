#include "kobito/tracking/detector.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "families.hpp"
extern "C" {
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
}

namespace kobito::tracking {

namespace {

struct FamilyEntry {
  std::string_view name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};
constexpr FamilyEntry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
};

}  // namespace

FamilyPtr CreateFamily(std::string_view name) {
  for (const FamilyEntry& e : kFamilies)
    if (e.name == name) return FamilyPtr(e.create(), FamilyDeleter{e.destroy});
  return nullptr;
}

const TagFamilies& KnownTagFamilies() {
  static const TagFamilies families = [] {
    TagFamilies out;
    for (const FamilyEntry& e : kFamilies)
      out.emplace(std::string(e.name), int(CreateFamily(e.name)->ncodes));
    return out;
  }();
  return families;
}

struct TagDetector::Impl {
  DetectorSettings settings;
  FamilyPtr family;
  apriltag_detector_t* td = nullptr;

  ~Impl() {
    if (td) apriltag_detector_destroy(td);
  }

  // Runs the detector on a view of `image` (no copy: the view shares the image's rows) and
  // appends accepted detections, shifted back to full-frame pixels.
  void Run(const GrayImage& image, const PixelRect& r, double decimate,
           std::vector<TagDetection>& out) {
    image_u8_t view{r.width, r.height, image.width,
                    const_cast<uint8_t*>(image.pixels.data()) + size_t(r.y) * image.width + r.x};
    td->quad_decimate = float(decimate);
    zarray_t* found = apriltag_detector_detect(td, &view);
    for (int i = 0; i < zarray_size(found); ++i) {
      apriltag_detection_t* d = nullptr;
      zarray_get(found, i, &d);
      if (d->hamming > settings.max_hamming || d->decision_margin < settings.min_decision_margin)
        continue;
      TagDetection t;
      t.id = d->id;
      t.hamming = d->hamming;
      t.margin = d->decision_margin;
      // apriltag puts pixel centres at half-integer coordinates; OpenCV at integers.
      for (int k = 0; k < 4; ++k)
        t.corners_px[k] = {d->p[k][0] + r.x - 0.5, d->p[k][1] + r.y - 0.5};
      out.push_back(t);
    }
    apriltag_detections_destroy(found);
  }
};

TagDetector::TagDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TagDetector::~TagDetector() = default;
TagDetector::TagDetector(TagDetector&&) noexcept = default;
TagDetector& TagDetector::operator=(TagDetector&&) noexcept = default;

const DetectorSettings& TagDetector::settings() const { return impl_->settings; }

Result<TagDetector> TagDetector::Create(const DetectorSettings& settings) {
  auto impl = std::make_unique<Impl>();
  impl->settings = settings;
  impl->family = CreateFamily(settings.family);
  if (!impl->family)
    return Fail("detector.family", fmt::format("unknown tag family '{}'", settings.family));
  impl->td = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl->td, impl->family.get(),
                                    std::max(0, settings.max_hamming));
  impl->td->nthreads = 1;
  impl->td->quad_sigma = float(settings.quad_sigma);
  impl->td->refine_edges = settings.refine_edges;
  impl->td->decode_sharpening = settings.decode_sharpening;
  return TagDetector(std::move(impl));
}

std::vector<TagDetection> TagDetector::Detect(const GrayImage& image) {
  std::vector<TagDetection> out;
  impl_->Run(image, {0, 0, image.width, image.height}, impl_->settings.quad_decimate, out);
  std::ranges::sort(out, {}, &TagDetection::id);
  return out;
}

std::vector<TagDetection> TagDetector::DetectInRegions(const GrayImage& image,
                                                       std::span<const PixelRect> regions) {
  std::vector<TagDetection> out;
  for (const PixelRect& r : regions) {
    const int x0 = std::clamp(r.x, 0, image.width), y0 = std::clamp(r.y, 0, image.height);
    const int x1 = std::clamp(r.x + r.width, 0, image.width),
              y1 = std::clamp(r.y + r.height, 0, image.height);
    if (x1 - x0 < 16 || y1 - y0 < 16) continue;
    impl_->Run(image, {x0, y0, x1 - x0, y1 - y0}, impl_->settings.roi_decimate, out);
  }
  std::ranges::stable_sort(out, {}, &TagDetection::id);
  auto dup = std::ranges::unique(out, {}, &TagDetection::id);
  out.erase(dup.begin(), dup.end());
  return out;
}

}  // namespace kobito::tracking
