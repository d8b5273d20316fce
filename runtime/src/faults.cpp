#include "kobito/runtime/faults.hpp"

#include <fmt/format.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

// Each kind's name in a spec, the fields it takes and those it needs.
struct KindSpec {
  FaultKind kind;
  std::string_view name;
  std::vector<std::string_view> fields;    // allowed
  std::vector<std::string_view> required;  // of those, needed
};

const std::vector<KindSpec>& Kinds() {
  static const std::vector<KindSpec> kinds = {
      {FaultKind::kCameraUnplug, "camera-unplug", {"every", "for"}, {"every", "for"}},
      {FaultKind::kStall, "stall", {"every", "for"}, {"every", "for"}},
      {FaultKind::kDrop, "drop", {"p"}, {"p"}},
      {FaultKind::kGarbage, "garbage", {"p"}, {"p"}},
      {FaultKind::kTruncate, "truncate", {"p"}, {"p"}},
      {FaultKind::kOcclude, "occlude", {"every", "for", "size"}, {"every", "for"}},
      {FaultKind::kDriveUnplug, "drive-unplug", {"every", "for"}, {"every", "for"}},
      {FaultKind::kDriveDrop, "drive-drop", {"p"}, {"p"}},
      {FaultKind::kDriveCorrupt, "drive-corrupt", {"p"}, {"p"}},
      {FaultKind::kDriveDelay, "drive-delay", {"every", "for", "ms"}, {"every", "for", "ms"}},
      {FaultKind::kNanBody, "nan-body", {"every"}, {"every"}},
      {FaultKind::kSlowFrame, "slow-frame", {"every", "ms"}, {"every", "ms"}},
      {FaultKind::kDiskFull, "disk-full", {"at", "every", "for"}, {"for"}},
  };
  return kinds;
}

bool Periodic(FaultKind k) {
  return k == FaultKind::kCameraUnplug || k == FaultKind::kStall || k == FaultKind::kOcclude ||
         k == FaultKind::kDriveUnplug || k == FaultKind::kDriveDelay || k == FaultKind::kNanBody ||
         k == FaultKind::kSlowFrame || k == FaultKind::kDiskFull;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

constexpr double kMaxPeriodS = 7 * 24 * 3600.0;  // a week, the longest run
constexpr double kMaxMsS = 60.0;                 // a slow frame or a delay of a minute at most

// "60s", "500ms", "10min", "2h", "3" (unit_s per bare number) -> seconds.
std::optional<double> ParseDuration(std::string_view text, double unit_s) {
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end == text.data()) return std::nullopt;
  const std::string_view unit(end, size_t(text.data() + text.size() - end));
  double scale = unit_s;
  if (unit == "ms")
    scale = 1e-3;
  else if (unit == "s")
    scale = 1;
  else if (unit == "min")
    scale = 60;
  else if (unit == "h")
    scale = 3600;
  else if (!unit.empty())
    return std::nullopt;
  if (!std::isfinite(value)) return std::nullopt;
  return value * scale;
}

StampNs Ns(double s) { return StampNs(std::llround(s * 1e9)); }

}  // namespace

const char* FaultName(FaultKind kind) {
  for (const KindSpec& k : Kinds())
    if (k.kind == kind) return k.name.data();
  return "?";
}

bool FaultPlan::has(FaultKind kind) const {
  return std::ranges::any_of(items, [&](const FaultItem& i) { return i.kind == kind; });
}

Result<FaultPlan> ParseFaultSpec(std::string_view spec, std::uint64_t seed) {
  FaultPlan plan{.items = {}, .seed = seed};
  int number = 0;
  for (size_t start = 0; start <= spec.size();) {
    const size_t stop = std::min(spec.find(';', start), spec.size());
    const std::string_view text = Trim(spec.substr(start, stop - start));
    start = stop + 1;
    if (text.empty()) continue;
    ++number;
    const std::string where = fmt::format("--faults: item {} \"{}\"", number, text);
    const size_t colon = text.find(':');
    const std::string_view name = Trim(text.substr(0, colon));
    const auto kind = std::ranges::find(Kinds(), name, &KindSpec::name);
    if (kind == Kinds().end()) {
      std::string names;
      for (const KindSpec& k : Kinds())
        names += fmt::format("{}{}", names.empty() ? "" : ", ", k.name);
      return Fail(where, fmt::format("unknown fault '{}' (one of {})", name, names));
    }
    FaultItem item{.kind = kind->kind};
    std::vector<std::string_view> seen;
    const std::string_view fields = colon == std::string_view::npos ? "" : text.substr(colon + 1);
    for (size_t f = 0; f <= fields.size() && !Trim(fields).empty();) {
      const size_t comma = std::min(fields.find(',', f), fields.size());
      const std::string_view field = Trim(fields.substr(f, comma - f));
      f = comma + 1;
      const size_t eq = field.find('=');
      const std::string_view key = Trim(field.substr(0, eq));
      if (eq == std::string_view::npos)
        return Fail(where, fmt::format("{}: expected field=value", key.empty() ? field : key));
      const std::string_view value = Trim(field.substr(eq + 1));
      if (std::ranges::find(kind->fields, key) == kind->fields.end())
        return Fail(where, fmt::format("{}: not a field of {} (it takes {})", key, name,
                                       fmt::join(kind->fields, ", ")));
      if (std::ranges::find(seen, key) != seen.end())
        return Fail(where, fmt::format("{}: given twice", key));
      seen.push_back(key);
      if (key == "p" || key == "size") {
        double v = 0;
        const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
        if (ec != std::errc() || end != value.data() + value.size() || !(v > 0 && v <= 1))
          return Fail(where, fmt::format("{}: '{}' is not a {} (more than 0, at most 1)", key,
                                         value, key == "p" ? "probability" : "share"));
        (key == "p" ? item.p : item.size) = v;
        continue;
      }
      const bool ms = key == "ms";
      const auto s = ParseDuration(value, ms ? 1e-3 : 1.0);
      if (!s)
        return Fail(where, fmt::format("{}: '{}' is not a duration (e.g. {})", key, value,
                                       ms ? "200 or 200ms" : "60s, 500ms, 10min, 2h"));
      const double most = ms ? kMaxMsS : kMaxPeriodS;
      if (!(*s > 0) || *s > most)
        return Fail(where,
                    fmt::format("{}: {} must be more than 0 and at most {} s", key, value, most));
      (key == "every" ? item.every_ns
       : key == "at"  ? item.at_ns
       : key == "for" ? item.for_ns
                      : item.ms_ns) = Ns(*s);
    }
    for (std::string_view need : kind->required)
      if (std::ranges::find(seen, need) == seen.end())
        return Fail(where, fmt::format("{}: missing ({} needs {})", need, name,
                                       fmt::join(kind->required, ", ")));
    if (item.kind == FaultKind::kDiskFull && item.at_ns > 0 && item.every_ns > 0)
      return Fail(where, "every: not with at (one window at a time, or one every period)");
    if (item.kind == FaultKind::kDiskFull && item.at_ns <= 0 && item.every_ns <= 0)
      return Fail(where, "at: missing (disk-full needs at or every, and for)");
    if (item.every_ns > 0 && item.for_ns >= item.every_ns)
      return Fail(where, "for: must be shorter than every (the fault would never end)");
    plan.items.push_back(item);
  }
  return plan;
}

FaultInjector::FaultInjector(FaultPlan plan, Logger& log)
    : plan_(std::move(plan)), log_(&log), rng_(plan_.seed), window_(plan_.items.size(), 0) {}

bool FaultInjector::Loud(FaultKind kind, StampNs t_ns) {
  if (Periodic(kind)) return true;
  std::optional<StampNs>& last = logged_ns_[size_t(kind)];
  if (last && t_ns - *last < Ns(60)) return false;
  last = t_ns;
  return true;
}

void FaultInjector::Inject(FaultKind kind, StampNs t_ns, StampNs until_ns, std::string_view what) {
  FaultCount& c = counts_[size_t(kind)];
  ++c.injected;
  Pending& p = pending_[size_t(kind)];
  if (p.count++ == 0) p = {.count = 1, .since_ns = t_ns, .until_ns = until_ns, .before = -1};
  p.until_ns = std::max(p.until_ns, until_ns);
  if (Loud(kind, t_ns))
    log_->Info("fault injected: {} at {:.2f} s{} ({} so far)", FaultName(kind), double(t_ns) * 1e-9,
               what, c.injected);
}

void FaultInjector::Recover(FaultKind kind, StampNs t_ns, std::string_view how) {
  Pending& p = pending_[size_t(kind)];
  FaultCount& c = counts_[size_t(kind)];
  c.recovered += p.count;
  if (Loud(kind, t_ns))
    log_->Info("fault recovered: {} at {:.2f} s, {:.2f} s after it was injected: {} ({} of {})",
               FaultName(kind), double(t_ns) * 1e-9, double(t_ns - p.since_ns) * 1e-9, how,
               c.recovered, c.injected);
  p = {};
}

bool FaultInjector::Active(FaultKind kind, StampNs t_ns) {
  bool active = false;
  for (size_t i = 0; i < plan_.items.size(); ++i) {
    const FaultItem& item = plan_.items[i];
    if (item.kind != kind || (item.every_ns <= 0 && item.at_ns <= 0)) continue;
    // A window at `at` is the item's first and only one.
    const std::int64_t k = item.at_ns > 0 ? (t_ns >= item.at_ns ? 1 : 0) : t_ns / item.every_ns;
    const StampNs start = item.at_ns > 0 ? item.at_ns : k * item.every_ns;
    const bool open = k >= 1 && t_ns - start < std::max<StampNs>(item.for_ns, 1);
    if (k > window_[i] && (open || item.for_ns == 0)) {
      window_[i] = k;
      if (kind == FaultKind::kOcclude) {
        std::uniform_real_distribution<double> u(0.0, 1.0 - item.size);
        region_share_ = {u(rng_), u(rng_), item.size};
      }
      Inject(kind, t_ns, start + item.for_ns,
             item.for_ns > 0 ? fmt::format(" for {:.2f} s", double(item.for_ns) * 1e-9) : "");
      if (item.for_ns == 0) active = true;  // an instant fault: once per period
    }
    active = active || (open && item.for_ns > 0);
  }
  return active;
}

bool FaultInjector::Strikes(FaultKind kind, StampNs t_ns) {
  bool struck = false;
  for (const FaultItem& item : plan_.items) {
    if (item.kind != kind || item.p <= 0) continue;
    if (std::bernoulli_distribution(item.p)(rng_)) {
      struck = true;
      Inject(kind, t_ns, t_ns, "");
    }
  }
  return struck;
}

FaultInjector::Region FaultInjector::OccludedRegion(int width, int height) const {
  return {.x = int(region_share_[0] * width),
          .y = int(region_share_[1] * height),
          .width = int(std::lround(region_share_[2] * width)),
          .height = int(std::lround(region_share_[2] * height))};
}

StampNs FaultInjector::DelayNs(StampNs t_ns) {
  if (!Active(FaultKind::kDriveDelay, t_ns)) return 0;
  StampNs delay = 0;
  for (const FaultItem& item : plan_.items)
    if (item.kind == FaultKind::kDriveDelay) delay = std::max(delay, item.ms_ns);
  return delay;
}

void FaultInjector::AtFrame(StampNs t_ns) { disk_full_ = Active(FaultKind::kDiskFull, t_ns); }

void FaultInjector::AfterFrame(const tr::TrackOutput& out, Pipeline& pipeline,
                               const propdrive::PropDriveStatus* drive, const FaultyDisk* disk) {
  const StampNs t = out.stamp_ns;
  const StampNs wall = SteadyNowNs();
  if (last_stamp_ns_ && t - *last_stamp_ns_ > Ns(1) && !withheld_) {
    ++gaps_;
    log_->Warn("frames {:.2f} s apart at {:.2f} s with no injected outage",
               double(t - *last_stamp_ns_) * 1e-9, double(t) * 1e-9);
  }
  if (last_wall_ns_ && wall - *last_wall_ns_ > Ns(1)) {
    ++wall_gaps_;
    log_->Warn("frames {:.2f} s apart on the wall clock at {:.2f} s",
               double(wall - *last_wall_ns_) * 1e-9, double(t) * 1e-9);
  }
  withheld_ = false;

  auto pending = [&](FaultKind k) -> Pending& { return pending_[size_t(k)]; };
  auto after = [&](FaultKind k) { return pending(k).count > 0 && t > pending(k).since_ns; };
  auto past = [&](FaultKind k) { return pending(k).count > 0 && t >= pending(k).until_ns; };
  for (FaultKind k : {FaultKind::kCameraUnplug, FaultKind::kStall})
    if (past(k)) Recover(k, t, "frames again");
  if (after(FaultKind::kDrop)) Recover(FaultKind::kDrop, t, "frames again");
  for (FaultKind k : {FaultKind::kGarbage, FaultKind::kTruncate})
    if (after(k) && out.camera_known) Recover(k, t, "the camera's pose known again");
  if (past(FaultKind::kOcclude) && out.camera_known)
    Recover(FaultKind::kOcclude, t, "the camera's pose known again");
  if (drive) {
    const bool connected = drive->state == propdrive::PropDriveState::kConnected;
    Pending& unplug = pending(FaultKind::kDriveUnplug);
    if (unplug.count > 0 && unplug.before < 0) unplug.before = drive->connects;
    if (past(FaultKind::kDriveUnplug) && connected && drive->connects > unplug.before)
      Recover(FaultKind::kDriveUnplug, t, "the prop drive reconnected");
    for (FaultKind k : {FaultKind::kDriveDrop, FaultKind::kDriveCorrupt})
      if (after(k) && connected) Recover(k, t, "the prop drive connected");
    if (past(FaultKind::kDriveDelay) && connected)
      Recover(FaultKind::kDriveDelay, t, "the prop drive connected");
  }
  const sim::World& world = pipeline.world();
  if (pending(FaultKind::kNanBody).count > 0 && pending(FaultKind::kNanBody).before >= 0 &&
      world.resets().kobitos > pending(FaultKind::kNanBody).before)
    Recover(FaultKind::kNanBody, t, "the world reset the Kobito");
  if (after(FaultKind::kSlowFrame)) Recover(FaultKind::kSlowFrame, t, "the next frame");
  if (Pending& full = pending(FaultKind::kDiskFull); disk && full.count > 0) {
    if (full.before < 0) full.before = disk->written();
    if (past(FaultKind::kDiskFull) && disk->written() > full.before)
      Recover(FaultKind::kDiskFull, t, "written to the disk again");
  }

  if (Active(FaultKind::kNanBody, t) && world.kobito_count() > 0) {
    const int k = std::uniform_int_distribution<int>(0, world.kobito_count() - 1)(rng_);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    pipeline.Push(k, {.at_body_m = {0, 0, 0}, .impulse_n_s = {nan, nan, nan}});
    Pending& p = pending(FaultKind::kNanBody);
    if (p.before < 0) p.before = world.resets().kobitos;
  }
  if (Active(FaultKind::kSlowFrame, t)) {
    StampNs ms = 0;
    for (const FaultItem& item : plan_.items)
      if (item.kind == FaultKind::kSlowFrame) ms = std::max(ms, item.ms_ns);
    std::this_thread::sleep_for(std::chrono::nanoseconds(ms));
  }
  last_stamp_ns_ = t;
  last_wall_ns_ = SteadyNowNs();
}

std::string FaultInjector::Summary() const {
  std::string text;
  for (const KindSpec& k : Kinds()) {
    if (!plan_.has(k.kind)) continue;
    const FaultCount& c = count(k.kind);
    // Not recovered from yet because the run ended first: in its window, or in the last frame.
    const Pending& p = pending_[size_t(k.kind)];
    const bool open = p.count > 0 && last_stamp_ns_ &&
                      (p.until_ns > *last_stamp_ns_ || p.since_ns >= *last_stamp_ns_);
    text += fmt::format("{}{} {}/{}{}", text.empty() ? "" : ", ", k.name, c.injected, c.recovered,
                        open ? fmt::format(" ({} open at the end)", p.count) : "");
  }
  return text;
}

FaultyFrameSource::FaultyFrameSource(tr::FrameSource& inner, FaultInjector& faults, bool real_time)
    : inner_(&inner), faults_(&faults), real_time_(real_time) {}

Result<tr::SourceStatus> FaultyFrameSource::Next(tr::Frame& out) {
  auto status = inner_->Next(out);
  if (!status || *status != tr::SourceStatus::kFrame) return status;
  const StampNs t = out.stamp_ns;
  if (!origin_ns_) origin_ns_ = SteadyNowNs() - t;
  faults_->AtFrame(t);  // the disk, full or not, for this frame's writes
  // Both asked, so each window is counted when it opens.
  const bool unplugged = faults_->Active(FaultKind::kCameraUnplug, t);
  const bool stalled = faults_->Active(FaultKind::kStall, t);
  if (unplugged || stalled || faults_->Strikes(FaultKind::kDrop, t)) {
    faults_->Withheld();
    if (real_time_) {
      const StampNs wait = *origin_ns_ + t - SteadyNowNs();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    }
    return tr::SourceStatus::kWaiting;
  }
  tr::GrayImage& image = out.image;
  if (faults_->Strikes(FaultKind::kGarbage, t)) {
    for (std::uint8_t& px : image.pixels) px = std::uint8_t(faults_->rng()());
  } else if (faults_->Strikes(FaultKind::kTruncate, t)) {
    const int cut = std::uniform_int_distribution<int>(0, image.height - 1)(faults_->rng());
    std::fill(image.pixels.begin() + std::ptrdiff_t(cut) * image.width, image.pixels.end(), 0);
  }
  if (faults_->Active(FaultKind::kOcclude, t)) {
    const FaultInjector::Region r = faults_->OccludedRegion(image.width, image.height);
    for (int y = r.y; y < std::min(image.height, r.y + r.height); ++y)
      std::fill_n(image.pixels.begin() + std::ptrdiff_t(y) * image.width + r.x,
                  std::min(r.width, image.width - r.x), std::uint8_t(128));
  }
  return tr::SourceStatus::kFrame;
}

ssize_t FaultyDisk::Write(int fd, std::span<const std::byte> bytes, off_t at) {
  if (faults_->disk_full()) {
    errno = ENOSPC;
    return -1;
  }
  const ssize_t n = ::pwrite(fd, bytes.data(), bytes.size(), at);
  if (n > 0) ++written_;
  return n;
}

FaultyV4l2Device::FaultyV4l2Device(std::unique_ptr<tr::V4l2Device> inner, FaultInjector& faults)
    : inner_(std::move(inner)), faults_(&faults) {}

int FaultyV4l2Device::Open(const std::string& path) {
  if (Gone()) return -ENOENT;
  return inner_->Open(path);
}

int FaultyV4l2Device::Ioctl(int fd, unsigned long request, void* arg) {
  if (Gone()) return -ENODEV;
  const int r = inner_->Ioctl(fd, request, arg);
  if (r < 0) return r;
  auto* b = static_cast<v4l2_buffer*>(arg);
  if (request == VIDIOC_QUERYBUF) offsets_[b->index] = b->m.offset;
  if (request == VIDIOC_DQBUF) {
    const StampNs t = inner_->Now();
    const auto map = maps_.find(offsets_[b->index]);
    if (faults_->Strikes(FaultKind::kGarbage, t) && map != maps_.end()) {
      auto* bytes = static_cast<std::uint8_t*>(map->second.first);
      for (std::size_t i = 0; i < std::min<std::size_t>(b->bytesused, map->second.second); ++i)
        bytes[i] = std::uint8_t(faults_->rng()());
    } else if (faults_->Strikes(FaultKind::kTruncate, t)) {
      b->bytesused /= 2;
    }
  }
  return r;
}

int FaultyV4l2Device::Poll(int fd, int timeout_ms) {
  if (Gone()) return -ENODEV;
  if (faults_->Active(FaultKind::kStall, inner_->Now())) {
    inner_->Sleep(timeout_ms);
    return 0;
  }
  return inner_->Poll(fd, timeout_ms);
}

void* FaultyV4l2Device::Map(int fd, std::size_t length, std::int64_t offset) {
  void* p = inner_->Map(fd, length, offset);
  if (p) maps_[offset] = {p, length};
  return p;
}

FaultyPropTransport::FaultyPropTransport(std::unique_ptr<propdrive::PropTransport> inner,
                                         FaultInjector& faults, std::function<StampNs()> clock)
    : inner_(std::move(inner)), faults_(&faults), clock_(std::move(clock)) {}

bool FaultyPropTransport::Gone() { return faults_->Active(FaultKind::kDriveUnplug, clock_()); }

Result<std::vector<propdrive::PropDeviceInfo>> FaultyPropTransport::Enumerate(
    const propdrive::PropDeviceMatch& match) {
  if (Gone()) return std::vector<propdrive::PropDeviceInfo>{};
  return inner_->Enumerate(match);
}

Result<void> FaultyPropTransport::Open(const propdrive::PropDeviceInfo& device) {
  if (Gone()) return Fail(Describe(device), "unplugged (an injected fault)");
  auto opened = inner_->Open(device);
  if (opened) device_ = device;
  return opened;
}

std::size_t FaultyPropTransport::Spoil(std::span<std::uint8_t> bytes, StampNs t_ns) {
  std::size_t kept = 0;
  for (std::uint8_t byte : bytes) {
    if (faults_->Strikes(FaultKind::kDriveDrop, t_ns)) continue;
    if (faults_->Strikes(FaultKind::kDriveCorrupt, t_ns))
      byte ^= std::uint8_t(1u << (faults_->rng()() % 8));
    bytes[kept++] = byte;
  }
  return kept;
}

propdrive::IoResult FaultyPropTransport::Write(std::span<const std::uint8_t> bytes,
                                               int timeout_ms) {
  if (Gone()) return {propdrive::IoStatus::kNoDevice, 0, "unplugged (an injected fault)"};
  scratch_.assign(bytes.begin(), bytes.end());
  const std::size_t kept = Spoil(scratch_, clock_());
  propdrive::IoResult r =
      kept > 0 ? inner_->Write(std::span(scratch_).first(kept), timeout_ms) : propdrive::IoResult{};
  if (r.status == propdrive::IoStatus::kOk)
    r.bytes = bytes.size();  // the host believes it all went out
  return r;
}

propdrive::IoResult FaultyPropTransport::Read(std::span<std::uint8_t> buffer, int timeout_ms) {
  if (Gone()) return {propdrive::IoStatus::kNoDevice, 0, "unplugged (an injected fault)"};
  const StampNs t = clock_();
  const StampNs delay = faults_->DelayNs(t);
  propdrive::IoResult r = inner_->Read(buffer, timeout_ms);
  if (r.status != propdrive::IoStatus::kOk && r.status != propdrive::IoStatus::kTimeout) return r;
  std::size_t n = Spoil(buffer.first(r.bytes), t);
  if (delay > 0 || !late_.empty()) {
    for (std::size_t i = 0; i < n; ++i) late_.emplace_back(t + delay, buffer[i]);
    n = 0;
    while (!late_.empty() && late_.front().first <= t && n < buffer.size()) {
      buffer[n++] = late_.front().second;
      late_.pop_front();
    }
  }
  return {n > 0 ? propdrive::IoStatus::kOk : propdrive::IoStatus::kTimeout, n, r.detail};
}

void FaultyPropTransport::PollEvents(int timeout_ms, std::vector<propdrive::HotplugEvent>& out) {
  inner_->PollEvents(timeout_ms, out);
  const bool gone = Gone();
  if (gone != gone_ && device_ && inner_->has_hotplug())
    out.push_back({.kind = gone ? propdrive::HotplugEvent::Kind::kLeft
                                : propdrive::HotplugEvent::Kind::kArrived,
                   .vid = device_->vid,
                   .pid = device_->pid,
                   .port = device_->port});
  gone_ = gone;
}

}  // namespace kobito::runtime
