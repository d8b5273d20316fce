#include "kobito/runtime/installation_loop.hpp"

#include <fmt/format.h>

#include "kobito/runtime/state_log.hpp"
#include "kobito/runtime/stop_signals.hpp"

namespace kobito::runtime {

namespace tr = kobito::tracking;

std::expected<std::unique_ptr<InstallationLoop>, SetupFailure> InstallationLoop::Open(
    const Installation& inst, Logger& log, const InstallationLoopOptions& options) {
  auto bad = [](SetupFailure::Kind kind, Error error) {
    return std::unexpected(SetupFailure{kind, std::move(error)});
  };
  const tr::TrackingConfig& def = inst.tracking;
  std::unique_ptr<InstallationLoop> l(new InstallationLoop(inst, log, options.drive));
  auto detector = tr::TagDetector::Create(def.detector);
  if (!detector) return bad(SetupFailure::kBadInput, detector.error());
  l->detector_ = std::move(*detector);
  auto pipeline = Pipeline::Create(
      inst.sim, {.drive = options.drive ? std::optional(options.drive->reach()) : std::nullopt});
  if (!pipeline) return bad(SetupFailure::kBadInput, pipeline.error());
  l->pipeline_ = std::move(*pipeline);
  if (options.window) {
    auto created = OpenInstallationWindow(inst, def.camera, *options.window);
    if (!created) return bad(SetupFailure::kWindow, created.error());
    l->window_ = std::move(*created);
    l->window_sink_.emplace(
        *l->window_, WindowSinkOptions{.shown = *options.window == window::Presentation::kVisible,
                                       .can_size_m = inst.sim.world.can_size_m});
  }
  if (StopRequested()) return bad(SetupFailure::kStopped, {"", "nothing written"});
  // The outputs last, so that nothing is written when the set-up fails.
  if (!options.record.empty()) {
    auto created = tr::TagTrackWriter::Create(options.record, tr::HeaderFor(def), options.force);
    if (!created) return bad(SetupFailure::kBadInput, created.error());
    l->recorder_ = std::move(*created);
  }
  if (!options.out.empty()) {
    auto created = PartialFile::Create(options.out, "the state log");
    if (!created) return bad(SetupFailure::kBadInput, created.error());
    auto header = StateLogHeader("demo", l->pipeline_->world(), 0);
    if (!header) return bad(SetupFailure::kBadInput, header.error());
    l->state_log_.emplace(std::move(*created));
    l->state_log_->stream() << *header << '\n';
    // On the disk before the run starts: a disk already full is refused here.
    if (auto flushed = l->state_log_->Flush(); !flushed)
      return bad(SetupFailure::kBadInput, flushed.error());
  }
  l->tracker_.emplace(def);
  return l;
}

Result<FrameLoopResult> InstallationLoop::Run(
    DetectionSource& source, FrameLoopSettings settings,
    std::function<Result<void>(const FrameResult&)> command) {
  settings.timing_every_s = inst_->def.log.timing_every_s;
  settings.display_latency_ms = DisplayLatencyMs(*inst_);
  loop_.emplace(settings, source, *tracker_, &*pipeline_, *log_,
                FrameSinks{.window = window_sink_ ? &*window_sink_ : nullptr,
                           .recorder = recorder_ ? &*recorder_ : nullptr,
                           .state_log = state_log_ ? &*state_log_ : nullptr,
                           .drive = drive_,
                           .command = std::move(command)});
  auto ran = loop_->Run();
  // What was written is finished however the loop ended: the state log committed, the tag track
  // closed (both durably).
  Result<void> finished = state_log_ ? state_log_->Commit() : Result<void>{};
  if (recorder_)
    if (auto closed = recorder_->Close(); !closed && finished) finished = closed;
  if (!ran) return ran;
  if (!finished) return std::unexpected(finished.error());
  return ran;
}

std::string InstallationLoop::DiskLoss() const {
  std::string text;
  auto add = [&text](std::int64_t lost, std::string_view what, const std::filesystem::path& file,
                     bool full) {
    if (lost > 0)
      text += fmt::format("{}{} {} of {}{}", text.empty() ? "" : ", ", lost, what,
                          file.filename().string(), full ? " (still full at the end)" : "");
  };
  if (recorder_)
    add(recorder_->records().dropped_total(), "frames", recorder_->path(),
        recorder_->records().full());
  if (state_log_)
    add(state_log_->records().dropped_total(), "frames", state_log_->target(),
        state_log_->records().full());
  add(log_->lost_lines(), "lines", log_->file(), false);
  return text;
}

}  // namespace kobito::runtime
