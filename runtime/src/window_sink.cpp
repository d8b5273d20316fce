#include "kobito/runtime/window_sink.hpp"

#include <fmt/format.h>

#include "kobito/runtime/frame_loop.hpp"
#include "kobito/tracking/projection.hpp"

namespace kobito::runtime {

namespace tr = kobito::tracking;

window::DrawStats DrawTracked(window::KobitoWindow& window, const tr::GrayImage& image,
                              const tr::TrackOutput& out, const Pipeline& pipeline,
                              double can_size_m, std::span<const tr::TagDetection> detections,
                              const FrameTiming& timing, DrawScratch& scratch) {
  const sim::World& world = pipeline.world();
  const auto n = size_t(world.kobito_count());
  scratch.draws.resize(n);
  scratch.labels.resize(n);
  for (int k = 0; k < world.kobito_count(); ++k) {
    const sim::KobitoView& kobito = world.kobito(k);
    const animation::Animator& animator = pipeline.poses().animator(k);
    scratch.draws[size_t(k)] = {kobito.T_table_body, &pipeline.poses().pose(k), k};
    scratch.labels[size_t(k)] = {sim::Name(kobito.ai.posture), ActionName(kobito.ai.action),
                                 animator.set_name(), animator.k()};
  }
  scratch.tags.clear();
  for (const tr::TagDetection& d : detections) scratch.tags.push_back({d.id, d.corners_px});
  scratch.timing.clear();
  for (int s = 0; s < kStageCount; ++s)
    if (timing.ns[size_t(s)] != FrameTiming::kNone)
      scratch.timing.push_back({StageName(Stage(s)), double(timing.ns[size_t(s)]) * 1e-6});
  const bool known = out.camera_known;
  const auto kobitos = known ? std::span<const window::KobitoDraw>(scratch.draws)
                             : std::span<const window::KobitoDraw>();
  return window.Draw(
      {.frame = window::View(image),
       .T_camera_table = known ? tr::Inverse(out.T_table_camera) : Pose{},
       .T_table_can = out.prop.T_table_can,
       .can_size_m = can_size_m,
       .can_present = known && out.prop.tracked,
       .kobitos = kobitos,
       .overlay = {.tags = scratch.tags, .labels = scratch.labels, .timing = scratch.timing}});
}

WindowSink::WindowSink(window::KobitoWindow& window, WindowSinkOptions options)
    : window_(&window), options_(std::move(options)) {}

Result<void> WindowSink::Take(const FrameResult& result, std::int64_t n, FrameTiming& timing) {
  const tr::TrackOutput& out = result.track;
  const bool png = options_.png_every > 0 && n % options_.png_every == 0;
  const tr::GrayImage* image = result.input.image;
  if (!image) {
    // The background is not the installation's work: kDraw and kFrameOut leave it out.
    if (!out.camera_known || !(options_.shown || png)) return {};
    background_ = options_.background->Render({out.T_table_camera, out.prop.T_table_can},
                                              std::uint64_t(out.frame));
    image = &background_;
  }
  const StampNs from_ns = SteadyNowNs();
  DrawTracked(*window_, *image, out, *result.pipeline, options_.can_size_m,
              result.input.detections->detections, timing, scratch_);
  timing[Stage::kDraw] = SteadyNowNs() - from_ns;
  timing[Stage::kFrameOut] = timing[Stage::kPosesReady] + timing[Stage::kDraw];
  if (png) {
    auto saved = window_->SaveScreenshot(options_.png_dir / fmt::format("{:06}.png", out.frame));
    if (!saved) return std::unexpected(saved.error());
    ++pngs_;
  }
  return {};
}

bool WindowSink::Closed() { return options_.shown && window_->PollEvents(); }

}  // namespace kobito::runtime
