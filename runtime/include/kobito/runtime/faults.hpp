// Fault injection at the installation's seams (docs/faults.md), off unless asked for: `kobito
// demo --faults SPEC`, the soak (scripts/soak) and the tests. Every fault goes in through an
// interface the installation already has, as a decorator around the real part:
//   - the frame source (FaultyFrameSource): frames withheld while the camera is unplugged or
//     stalled, dropped, garbage, truncated, or with a region occluded (no tags seen there);
//   - the V4L2 seam (FaultyV4l2Device): the device gone (ENODEV) and back, polls that time out,
//     garbage and short buffers, so the V4L2 source's own reopening is what recovers;
//   - the prop drive's byte link (FaultyPropTransport): unplugged and back, bytes dropped,
//     corrupted or delayed, for any PropTransport (libusb or the simulated device's);
//   - the world (FaultInjector::AfterFrame): a NaN in a Kobito's state; a frame taking long;
//   - the disk (FaultyDisk, the record files' seam): full, so the log, the tag track and the
//     state log drop records and go on when it has room again.
// Times are stream time (the frames' stamps, the demo's simulated clock): an accelerated run
// injects on the same schedule as a real-time one. Random draws come from the plan's seed.
// Each fault injected and each recovery from it is counted per kind and logged.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/config/record_file.hpp"
#include "kobito/config/types.hpp"
#include "kobito/propdrive/drive.hpp"
#include "kobito/propdrive/transport.hpp"
#include "kobito/runtime/logger.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/tracker.hpp"
#include "kobito/tracking/v4l2_source.hpp"

namespace kobito::runtime {

enum class FaultKind {
  kCameraUnplug,  // every, for: no frames, the device gone
  kStall,         // every, for: no frames, the device still there
  kDrop,          // p: a frame lost
  kGarbage,       // p: a frame of noise
  kTruncate,      // p: a frame cut short (its bottom rows missing)
  kOcclude,       // every, for, size: a region of the image hidden
  kDriveUnplug,   // every, for: the prop drive's USB link gone
  kDriveDrop,     // p: a byte of the link lost
  kDriveCorrupt,  // p: a byte of the link with a bit flipped
  kDriveDelay,    // every, for, ms: the device's bytes arrive late
  kNanBody,       // every: a Kobito's state becomes NaN
  kSlowFrame,     // every, ms: a frame takes that long
  kDiskFull,      // at or every, for: every write to the disk fails with ENOSPC
};
inline constexpr int kFaultKindCount = 13;
const char* FaultName(FaultKind kind);  // "camera-unplug", as in a spec

// One item of a spec. Periodic items open a window at every, 2 every, 3 every, ... (stream time),
// or once at at_ns, lasting for_ns; random ones strike each frame (camera) or byte (drive) with
// probability p.
struct FaultItem {
  FaultKind kind = FaultKind::kDrop;
  StampNs every_ns = 0;
  StampNs at_ns = 0;  // disk-full: the one window's start, instead of every
  StampNs for_ns = 0;
  double p = 0.0;
  StampNs ms_ns = 0;  // slow-frame: how long the frame takes; drive-delay: the bytes' latency
  double size = 0.5;  // occlude: the region's width and height, share of the image's
};

struct FaultPlan {
  std::vector<FaultItem> items;
  std::uint64_t seed = 1;
  bool has(FaultKind kind) const;
};

// "camera-unplug:every=60s,for=3s;garbage:p=0.01;slow-frame:every=45s,ms=200". Durations take
// ms, s, min or h (a bare number is seconds; ms=200 is milliseconds). Errors name the item and the
// field, e.g. `--faults: item 2 "garbage:p=2": p: 2 is not a probability (0 to 1)`.
Result<FaultPlan> ParseFaultSpec(std::string_view spec, std::uint64_t seed);

class FaultyDisk;

struct FaultCount {
  std::int64_t injected = 0;
  std::int64_t recovered = 0;
};

// The plan's schedule and random draws, the counters, and the recoveries as the installation
// shows them (AfterFrame). The decorators below ask it what to do.
class FaultInjector {
 public:
  FaultInjector(FaultPlan plan, Logger& log);

  // Whether a window of `kind` is open at `t_ns`; the first time a window is seen open it is
  // counted and logged as injected.
  bool Active(FaultKind kind, StampNs t_ns);
  // One draw for each random item of `kind`: true (counted as injected) with its p.
  bool Strikes(FaultKind kind, StampNs t_ns);
  // occlude: the region of the current window, in pixels of a `width` x `height` image.
  struct Region {
    int x = 0, y = 0, width = 0, height = 0;
  };
  Region OccludedRegion(int width, int height) const;
  // drive-delay: the latency of the open window (0 when none).
  StampNs DelayNs(StampNs t_ns);
  std::mt19937_64& rng() { return rng_; }
  // A frame source withheld a frame (an outage: the gap it leaves is not the installation's).
  void Withheld() { withheld_ = true; }
  // A frame at `t_ns` comes (the frame source's call, before anything is written for it):
  // whether the disk is full for its writes.
  void AtFrame(StampNs t_ns);
  bool disk_full() const { return disk_full_; }  // any thread (the log's writes)

  // The frame loop's last sink, after the prop drive's (frame_loop.hpp): injects this frame's NaN
  // body and slow frame, and counts the recoveries the frame shows: frames again after an
  // outage, the camera's pose known again after garbage or occlusion, the prop drive connected
  // again, the NaN body reset by the world, the disk written again. Also counts frames more than 1
  // s apart (stream time, and wall clock) that no injected outage explains.
  void AfterFrame(const tracking::TrackOutput& out, Pipeline& pipeline,
                  const propdrive::PropDriveStatus* drive, const FaultyDisk* disk = nullptr);

  const FaultCount& count(FaultKind kind) const { return counts_[size_t(kind)]; }
  std::int64_t unexplained_gaps() const { return gaps_; }
  std::int64_t unexplained_wall_gaps() const { return wall_gaps_; }
  // "camera-unplug 6/6, garbage 120/119 (1 open at the end)": injected/recovered for each kind
  // in the plan, and those the run ended too soon to recover from.
  std::string Summary() const;

 private:
  struct Pending {
    std::int64_t count = 0;
    StampNs since_ns = 0;      // the first injection not yet recovered from
    StampNs until_ns = 0;      // its window's end
    std::int64_t before = -1;  // resets or connects when it was injected (-1: not yet seen)
  };
  void Inject(FaultKind kind, StampNs t_ns, StampNs until_ns, std::string_view what);
  void Recover(FaultKind kind, StampNs t_ns, std::string_view how);
  bool Loud(FaultKind kind, StampNs t_ns);  // random kinds: log at most once a minute

  FaultPlan plan_;
  Logger* log_;
  std::mt19937_64 rng_;
  std::vector<std::int64_t> window_;  // per item: the last window counted
  std::array<FaultCount, kFaultKindCount> counts_{};
  std::array<Pending, kFaultKindCount> pending_{};
  std::array<std::optional<StampNs>, kFaultKindCount> logged_ns_{};
  std::array<double, 3> region_share_{};  // occlude: x, y and size, shares of the image
  std::optional<StampNs> last_stamp_ns_, last_wall_ns_;
  bool withheld_ = false;
  std::atomic<bool> disk_full_ = false;
  std::int64_t gaps_ = 0, wall_gaps_ = 0;
};

// The disk with the disk-full fault of the plan (installed with ScopedDiskSeam, record_file.hpp):
// while its window is open at the last frame's stamp (FaultInjector::AtFrame), every write fails
// with ENOSPC, as on a full disk; else pwrite(2).
class FaultyDisk final : public DiskSeam {
 public:
  explicit FaultyDisk(const FaultInjector& faults) : faults_(&faults) {}
  ssize_t Write(int fd, std::span<const std::byte> bytes, off_t at) override;
  std::int64_t written() const { return written_; }  // writes that went through

 private:
  const FaultInjector* faults_;
  std::atomic<std::int64_t> written_ = 0;
};

// A frame source with the camera faults of the plan. While a camera-unplug or stall window is
// open (at the inner frames' stamps) frames are taken from `inner` and withheld (kWaiting), so
// the stream goes on underneath; with `real_time` a withheld frame is waited for until it is due,
// like a real camera's.
class FaultyFrameSource final : public tracking::FrameSource {
 public:
  FaultyFrameSource(tracking::FrameSource& inner, FaultInjector& faults, bool real_time);
  Result<tracking::SourceStatus> Next(tracking::Frame& out) override;
  std::optional<tracking::SceneTruth> truth() const override { return inner_->truth(); }
  bool stamps_are_exposures() const override { return inner_->stamps_are_exposures(); }

 private:
  tracking::FrameSource* inner_;
  FaultInjector* faults_;
  bool real_time_;
  std::optional<StampNs> origin_ns_;  // wall clock minus stamp of the first frame
};

// The V4L2 seam with the camera faults of the plan, at the device's clock (Now()): unplugged,
// the device cannot be opened and every call fails with ENODEV; stalled, polls time out;
// garbage fills a dequeued buffer with noise; truncate halves its bytes used (the source skips
// such a frame).
class FaultyV4l2Device final : public tracking::V4l2Device {
 public:
  FaultyV4l2Device(std::unique_ptr<tracking::V4l2Device> inner, FaultInjector& faults);
  int Open(const std::string& path) override;
  void Close(int fd) override { inner_->Close(fd); }
  int Ioctl(int fd, unsigned long request, void* arg) override;
  int Poll(int fd, int timeout_ms) override;
  void* Map(int fd, std::size_t length, std::int64_t offset) override;
  void Unmap(void* address, std::size_t length) override { inner_->Unmap(address, length); }
  void Sleep(int ms) override { inner_->Sleep(ms); }
  StampNs Now() override { return inner_->Now(); }
  std::string UsbSerial(const std::string& path) override { return inner_->UsbSerial(path); }

 private:
  bool Gone() { return faults_->Active(FaultKind::kCameraUnplug, inner_->Now()); }
  std::unique_ptr<tracking::V4l2Device> inner_;
  FaultInjector* faults_;
  std::map<std::uint32_t, std::int64_t> offsets_;               // buffer index -> its map offset
  std::map<std::int64_t, std::pair<void*, std::size_t>> maps_;  // map offset -> address, length
};

// The prop drive's byte link with the drive faults of the plan, at `clock` (stream time).
// Unplugged, no device is enumerated or opened, transfers fail with kNoDevice and, with hotplug,
// the device's departure and return are reported; bytes are dropped or corrupted in both
// directions; delayed, the device's bytes are held back for the window's latency.
class FaultyPropTransport final : public propdrive::PropTransport {
 public:
  FaultyPropTransport(std::unique_ptr<propdrive::PropTransport> inner, FaultInjector& faults,
                      std::function<StampNs()> clock);
  Result<std::vector<propdrive::PropDeviceInfo>> Enumerate(
      const propdrive::PropDeviceMatch& match) override;
  Result<void> Open(const propdrive::PropDeviceInfo& device) override;
  void Close() override { inner_->Close(); }
  bool is_open() const override { return inner_->is_open(); }
  propdrive::IoResult Write(std::span<const std::uint8_t> bytes, int timeout_ms) override;
  propdrive::IoResult Read(std::span<std::uint8_t> buffer, int timeout_ms) override;
  bool has_hotplug() const override { return inner_->has_hotplug(); }
  void PollEvents(int timeout_ms, std::vector<propdrive::HotplugEvent>& out) override;

 private:
  bool Gone();
  // Drops and corrupts bytes of `bytes` in place; returns how many are left.
  std::size_t Spoil(std::span<std::uint8_t> bytes, StampNs t_ns);
  std::unique_ptr<propdrive::PropTransport> inner_;
  FaultInjector* faults_;
  std::function<StampNs()> clock_;
  bool gone_ = false;                                // as last reported by PollEvents
  std::optional<propdrive::PropDeviceInfo> device_;  // the last one opened
  std::vector<std::uint8_t> scratch_;
  std::deque<std::pair<StampNs, std::uint8_t>> late_;  // delayed bytes and when they arrive
};

}  // namespace kobito::runtime
