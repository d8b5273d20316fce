#include "kobito/runtime/frame_timing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace kobito::runtime {
namespace {

// Bin 0 holds times below kLowNs; bin k >= 1 holds [kLowNs * kRatio^(k-1), kLowNs * kRatio^k).
constexpr double kLowNs = 1e3;
constexpr double kRatio = 1.04;
constexpr int kBins = 2 + 411;  // 1.04^411 = 1e7: up to 10 s, then one overflow bin
const double kLogRatio = std::log(kRatio);

int BinOf(std::int64_t ns) {
  if (double(ns) < kLowNs) return 0;
  return std::min(kBins - 1, 1 + int(std::log(double(ns) / kLowNs) / kLogRatio));
}

// The geometric middle of bin k, in ns.
double MiddleNs(int k) { return k == 0 ? kLowNs / 2 : kLowNs * std::pow(kRatio, k - 0.5); }

}  // namespace

std::string_view StageName(Stage stage) {
  static constexpr std::array<std::string_view, kStageCount> kNames{
      "detect", "track",       "sim",       "animation",       "log",
      "draw",   "poses_ready", "frame_out", "motion_to_photon"};
  return kNames[size_t(stage)];
}

StampNs SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void FrameTiming::Start(std::int64_t frame_index, StampNs stamp, StampNs in) {
  frame = frame_index;
  stamp_ns = stamp;
  in_ns = in;
  ns.fill(kNone);
}

void FrameTiming::Add(Stage s, std::int64_t d_ns) {
  std::int64_t& v = ns[size_t(s)];
  v = (v == kNone ? 0 : v) + d_ns;
}

TimingStats::TimingStats() : bins_(size_t(kStageCount) * kBins, 0) {}

void TimingStats::Add(const FrameTiming& t) {
  for (int s = 0; s < kStageCount; ++s) {
    const std::int64_t ns = t.ns[size_t(s)];
    if (ns == FrameTiming::kNone) continue;
    const std::int64_t clamped = std::max<std::int64_t>(ns, 0);
    ++bins_[size_t(s) * kBins + size_t(BinOf(clamped))];
    ++count_[size_t(s)];
    sum_ns_[size_t(s)] += clamped;
    max_ns_[size_t(s)] = std::max(max_ns_[size_t(s)], clamped);
  }
}

void TimingStats::Clear() {
  std::ranges::fill(bins_, 0);
  count_.fill(0);
  sum_ns_.fill(0);
  max_ns_.fill(0);
}

double TimingStats::PercentileMs(Stage s, double q) const {
  const std::int64_t n = count_[size_t(s)];
  if (n == 0) return 0.0;
  const auto rank = std::clamp<std::int64_t>(std::int64_t(std::ceil(q * double(n))), 1, n);
  if (rank == n) return MaxMs(s);
  std::int64_t seen = 0;
  for (int k = 0; k < kBins; ++k) {
    seen += bins_[size_t(s) * kBins + size_t(k)];
    // The top bins are bounded by the largest sample, which is known exactly.
    if (seen >= rank) return std::min(MiddleNs(k), double(max_ns_[size_t(s)])) * 1e-6;
  }
  return MaxMs(s);
}

double TimingStats::MeanMs(Stage s) const {
  const std::int64_t n = count_[size_t(s)];
  return n ? double(sum_ns_[size_t(s)]) / double(n) * 1e-6 : 0.0;
}

double TimingStats::MaxMs(Stage s) const { return double(max_ns_[size_t(s)]) * 1e-6; }

std::string TimingStats::Line() const {
  std::string line;
  std::int64_t frames = 0;
  for (int s = 0; s < kStageCount; ++s) {
    const auto stage = Stage(s);
    if (count(stage) == 0) continue;
    frames = std::max(frames, count(stage));
    line += fmt::format("{}{} {:.2f}/{:.2f}", line.empty() ? "" : " | ", StageName(stage),
                        PercentileMs(stage, 0.5), PercentileMs(stage, 0.99));
  }
  return fmt::format("{} ms (p50/p99 over {} frames)", line, frames);
}

}  // namespace kobito::runtime
