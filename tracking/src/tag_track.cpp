#include "kobito/tracking/tag_track.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <utility>

#include "families.hpp"
#include "kobito/config/durable_file.hpp"
#include "kobito/config/regular_file.hpp"

namespace kobito::tracking {
namespace {

static_assert(std::endian::native == std::endian::little, "tag tracks are written little-endian");

constexpr char kMagic[8] = {'K', 'O', 'B', 'I', 'T', 'O', 'T', 'T'};
constexpr std::uint32_t kVersion = 1;
constexpr size_t kFileHeaderBytes = sizeof(kMagic) + 4;
constexpr size_t kRecordHeaderBytes = 8;               // payload length, CRC-32 of the payload
constexpr std::uint32_t kMaxPayloadBytes = 16u << 20;  // far above any real record
constexpr std::uint32_t kMaxDetections = 4096;
constexpr std::uint32_t kMaxLayouts = 64, kMaxTags = 4096;
constexpr std::uint8_t kHeaderKind = 1, kFrameKind = 2;

std::uint32_t Crc32(std::span<const std::uint8_t> data) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::uint8_t b : data) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Writing: fixed-width little-endian values.
struct Out {
  std::vector<std::uint8_t>& b;
  template <class T>
  void Put(T v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
  }
  void Str(const std::string& s) {
    Put(std::uint16_t(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
};

// Reading one record's payload; the first problem is kept and later reads return zeros.
struct In {
  std::span<const std::uint8_t> b;
  size_t at = 0;
  std::string error;
  template <class T>
  T Get() {
    T v{};
    if (!error.empty()) return v;
    if (b.size() - at < sizeof(T)) {
      error = "record ends early";
      return v;
    }
    std::memcpy(&v, b.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  std::string Str() {
    const auto n = Get<std::uint16_t>();
    if (!error.empty()) return {};
    if (b.size() - at < n) {
      error = "record ends early";
      return {};
    }
    std::string s(reinterpret_cast<const char*>(b.data() + at), n);
    at += n;
    return s;
  }
  double Finite(const char* what) {
    const double v = Get<double>();
    if (error.empty() && !std::isfinite(v)) error = fmt::format("{} is not finite", what);
    return v;
  }
  void Fail(std::string what) {
    if (error.empty()) error = std::move(what);
  }
};

// Fills in the record's length and CRC in front of its payload (at `payload_at`).
void SealRecord(std::vector<std::uint8_t>& buffer, size_t payload_at) {
  const auto len = std::uint32_t(buffer.size() - payload_at);
  const std::uint32_t crc = Crc32(std::span(buffer).subspan(payload_at));
  std::memcpy(buffer.data() + payload_at - kRecordHeaderBytes, &len, 4);
  std::memcpy(buffer.data() + payload_at - kRecordHeaderBytes + 4, &crc, 4);
}

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void PutPose(Out& o, const Pose& T) {
  for (double v : {T.p.x, T.p.y, T.p.z, T.q.w, T.q.x, T.q.y, T.q.z}) o.Put(v);
}

void EncodeHeader(const TagTrackHeader& h, std::vector<std::uint8_t>& b) {
  Out o{b};
  o.Put(kHeaderKind);
  o.Str(h.family);
  const CameraModel& c = h.camera;
  o.Put(std::uint32_t(c.width_px));
  o.Put(std::uint32_t(c.height_px));
  for (double v : {c.fx_px, c.fy_px, c.cx_px, c.cy_px}) o.Put(v);
  for (double v : c.distortion) o.Put(v);
  o.Put(std::uint32_t(h.layouts.size()));
  for (const TagLayout& l : h.layouts) {
    o.Str(l.name);
    o.Str(l.family);
    o.Put(std::uint32_t(l.tags.size()));
    for (const TagPlacement& t : l.tags) {
      o.Put(std::int32_t(t.id));
      o.Put(t.size_m);
      PutPose(o, t.T_object_tag);
    }
  }
}

void EncodeFrame(const TagTrackFrame& f, std::vector<std::uint8_t>& b) {
  Out o{b};
  o.Put(kFrameKind);
  o.Put(std::int64_t(f.frame));
  o.Put(std::int64_t(f.stamp_ns));
  o.Put(std::uint32_t(f.width_px));
  o.Put(std::uint32_t(f.height_px));
  o.Put(std::uint8_t(f.full_frame ? 1 : 0));
  o.Put(std::uint32_t(f.detections.size()));
  for (const TagDetection& d : f.detections) {
    o.Put(std::int32_t(d.id));
    o.Put(std::uint8_t(d.hamming));
    o.Put(d.margin);
    for (const glm::dvec2& c : d.corners_px) o.Put(c.x), o.Put(c.y);
  }
}

std::string DecodeHeader(In& in, TagTrackHeader& h, int& family_codes) {
  if (in.Get<std::uint8_t>() != kHeaderKind) in.Fail("the first record is not a header");
  h.family = in.Str();
  FamilyPtr family = in.error.empty() ? CreateFamily(h.family) : nullptr;
  if (!family) in.Fail(fmt::format("unknown tag family '{}'", h.family));
  family_codes = family ? int(family->ncodes) : 0;
  CameraModel& c = h.camera;
  c.width_px = int(in.Get<std::uint32_t>());
  c.height_px = int(in.Get<std::uint32_t>());
  if (in.error.empty() &&
      (c.width_px < 16 || c.width_px > 16384 || c.height_px < 16 || c.height_px > 16384))
    in.Fail(fmt::format("camera size {}x{} out of range", c.width_px, c.height_px));
  c.fx_px = in.Finite("fx");
  c.fy_px = in.Finite("fy");
  c.cx_px = in.Finite("cx");
  c.cy_px = in.Finite("cy");
  // The bounds of the camera files (kobito/config/tracking_def.hpp): a header is config too.
  if (in.error.empty() &&
      !(c.fx_px > 0 && c.fx_px <= kMaxFocalPx && c.fy_px > 0 && c.fy_px <= kMaxFocalPx &&
        c.cx_px >= 0 && c.cx_px <= c.width_px && c.cy_px >= 0 && c.cy_px <= c.height_px))
    in.Fail(fmt::format(
        "camera fx {} fy {} cx {} cy {}: focal lengths must be in (0, {}] px and the principal "
        "point in the image",
        c.fx_px, c.fy_px, c.cx_px, c.cy_px, kMaxFocalPx));
  for (double& d : c.distortion) d = in.Finite("distortion");
  if (in.error.empty() &&
      std::ranges::any_of(c.distortion, [](double d) { return std::abs(d) > kMaxDistortion; }))
    in.Fail(fmt::format("camera distortion outside -{}..{}", kMaxDistortion, kMaxDistortion));
  const auto layouts = in.Get<std::uint32_t>();
  if (layouts > kMaxLayouts) in.Fail(fmt::format("{} layouts (at most {})", layouts, kMaxLayouts));
  for (std::uint32_t i = 0; i < layouts && in.error.empty(); ++i) {
    TagLayout l;
    l.name = in.Str();
    l.family = in.Str();
    const auto tags = in.Get<std::uint32_t>();
    if (tags > kMaxTags)
      in.Fail(fmt::format("layout '{}' has {} tags (at most {})", l.name, tags, kMaxTags));
    for (std::uint32_t k = 0; k < tags && in.error.empty(); ++k) {
      TagPlacement t;
      t.id = in.Get<std::int32_t>();
      t.size_m = in.Finite("tag size");
      Pose& T = t.T_object_tag;
      T.p = {in.Finite("tag position"), in.Finite("tag position"), in.Finite("tag position")};
      const double w = in.Finite("tag rotation"), x = in.Finite("tag rotation");
      const double y = in.Finite("tag rotation"), z = in.Finite("tag rotation");
      T.q = glm::dquat(w, x, y, z);
      if (in.error.empty() && (t.id < 0 || t.id >= family_codes))
        in.Fail(fmt::format("layout '{}': tag id {} is not in {}", l.name, t.id, h.family));
      if (in.error.empty() && !(t.size_m > 0))
        in.Fail(fmt::format("layout '{}': tag {} has size {}", l.name, t.id, t.size_m));
      if (in.error.empty() && std::abs(glm::length(T.q) - 1.0) > 1e-6)
        in.Fail(fmt::format("layout '{}': tag {} rotation is not a unit quaternion", l.name, t.id));
      l.tags.push_back(t);
    }
    h.layouts.push_back(std::move(l));
  }
  return in.error;
}

std::string DecodeFrame(In& in, const TagTrackHeader& h, int family_codes, TagTrackFrame& f) {
  if (in.Get<std::uint8_t>() != kFrameKind) in.Fail("not a frame record");
  f.frame = in.Get<std::int64_t>();
  f.stamp_ns = in.Get<std::int64_t>();
  f.width_px = int(in.Get<std::uint32_t>());
  f.height_px = int(in.Get<std::uint32_t>());
  const auto full = in.Get<std::uint8_t>();
  if (in.error.empty() && full > 1) in.Fail(fmt::format("full-frame flag {} is not 0 or 1", full));
  f.full_frame = full == 1;
  if (in.error.empty() && (f.width_px != h.camera.width_px || f.height_px != h.camera.height_px))
    in.Fail(fmt::format("image size {}x{} differs from the camera's {}x{}", f.width_px, f.height_px,
                        h.camera.width_px, h.camera.height_px));
  const auto n = in.Get<std::uint32_t>();
  if (n > kMaxDetections) in.Fail(fmt::format("{} detections (at most {})", n, kMaxDetections));
  for (std::uint32_t i = 0; i < n && in.error.empty(); ++i) {
    TagDetection d;
    d.id = in.Get<std::int32_t>();
    d.hamming = in.Get<std::uint8_t>();
    d.margin = in.Get<float>();
    for (glm::dvec2& c : d.corners_px) c = {in.Finite("corner"), in.Finite("corner")};
    if (!in.error.empty()) break;
    if (d.id < 0 || d.id >= family_codes)
      in.Fail(fmt::format("tag id {} is not in {}", d.id, h.family));
    if (d.hamming > 3)
      in.Fail(fmt::format("tag {}: hamming distance {} (at most 3)", d.id, d.hamming));
    if (!std::isfinite(d.margin) || d.margin < 0)
      in.Fail(fmt::format("tag {}: decision margin {} out of range", d.id, d.margin));
    for (int k = 0; k < 4; ++k) {
      const glm::dvec2& c = d.corners_px[k];
      // Corners may lie a little outside the image (a tag cut by the border), not far.
      if (c.x < -f.width_px || c.x > 2.0 * f.width_px || c.y < -f.height_px ||
          c.y > 2.0 * f.height_px)
        in.Fail(fmt::format("tag {}: corner {} at ({}, {}) is far outside the {}x{} image", d.id, k,
                            c.x, c.y, f.width_px, f.height_px));
    }
    f.detections.push_back(d);
  }
  return in.error;
}

// A record that runs past the end of the file is a cut tail when it is the start of a frame record
// as the writer wrote it: a frame kind and a length that its detection count gives. A length
// inside the file that is garbage also runs past the end, but does not fit the record after it:
// the reason, or nothing for a cut tail. `payload` is what the file holds of the payload.
std::optional<std::string> NotACutFrame(std::span<const std::uint8_t> payload, std::uint32_t len) {
  constexpr size_t kCountAt = 26, kFixedBytes = 30, kDetectionBytes = 73;
  if (payload.empty()) return std::nullopt;
  if (payload[0] != kFrameKind)
    return fmt::format(
        "length {} runs past the end of the file and the record is not a frame: "
        "the record is corrupt",
        len);
  if (payload.size() < kFixedBytes) return std::nullopt;
  std::uint32_t count = 0;
  std::memcpy(&count, payload.data() + kCountAt, 4);
  const std::uint64_t fits = kFixedBytes + std::uint64_t{count} * kDetectionBytes;
  if (len == fits) return std::nullopt;
  return fmt::format(
      "length {} does not fit the record's {} detections ({} bytes): the record "
      "is corrupt",
      len, count, fits);
}

// The header's camera and "table" and "can" layouts as a TrackingConfig of its family, held to the
// checks of the config's layouts (CheckLayouts). Errors are reported at `where`.
Result<TrackingConfig> RecordedModels(const TagTrackHeader& header, const std::string& where) {
  TrackingConfig d;
  d.detector.family = header.family;
  d.camera = header.camera;
  bool table = false, can = false;
  for (const TagLayout& l : header.layouts) {
    if (l.name == "table") d.table = l, table = true;
    if (l.name == "can") d.can = l, can = true;
  }
  if (!table || !can) return Fail(where, "the header lacks the \"table\" or the \"can\" layout");
  if (auto ok = CheckLayouts(d, where); !ok) return std::unexpected(ok.error());
  return d;
}

}  // namespace

TagTrackHeader HeaderFor(const TrackingConfig& def) {
  return {def.detector.family, def.camera, {def.table, def.can}};
}

Result<TrackingConfig> WithRecordedModels(const TrackingConfig& def, const TagTrackHeader& header) {
  if (header.family != def.detector.family)
    return Fail("tag track", fmt::format("recorded with {}, the config detects {}", header.family,
                                         def.detector.family));
  auto recorded = RecordedModels(header, "tag track");
  if (!recorded) return std::unexpected(recorded.error());
  TrackingConfig out = def;
  out.camera = recorded->camera;
  out.table = std::move(recorded->table);
  out.can = std::move(recorded->can);
  return out;
}

TagTrackWriter::TagTrackWriter(int fd, std::filesystem::path path, std::filesystem::path temporary,
                               bool named, bool replace)
    : fd_(fd),
      path_(std::move(path)),
      temporary_(std::move(temporary)),
      named_(named),
      replace_(replace),
      file_(fd, 0),
      synced_ns_(SteadyNs()) {}
TagTrackWriter::~TagTrackWriter() { (void)Close(); }
TagTrackWriter::TagTrackWriter(TagTrackWriter&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)),
      path_(std::move(o.path_)),
      temporary_(std::move(o.temporary_)),
      named_(o.named_),
      replace_(o.replace_),
      file_(o.file_),
      frames_(o.frames_),
      synced_ns_(o.synced_ns_),
      buffer_(std::move(o.buffer_)) {}
TagTrackWriter& TagTrackWriter::operator=(TagTrackWriter&& o) noexcept {
  if (this != &o) {
    (void)Close();
    fd_ = std::exchange(o.fd_, -1);
    path_ = std::move(o.path_);
    temporary_ = std::move(o.temporary_);
    named_ = o.named_;
    replace_ = o.replace_;
    file_ = o.file_;
    frames_ = o.frames_;
    synced_ns_ = o.synced_ns_;
    buffer_ = std::move(o.buffer_);
  }
  return *this;
}

namespace {
// Gives the file a name beside `target` that nobody uses: `give(name)` links or creates it and
// returns false with errno EEXIST when the name is taken. The name, or nothing (errno says why).
template <class Give>
std::optional<std::filesystem::path> GiveUniqueName(const std::filesystem::path& target,
                                                    Give give) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::filesystem::path name = fmt::format("{}.{}-{}.new", target.string(), ::getpid(), attempt);
    if (give(name)) return name;
    if (errno != EEXIST) return std::nullopt;
  }
  return std::nullopt;
}
}  // namespace

Result<TagTrackWriter> TagTrackWriter::Create(const std::filesystem::path& path,
                                              const TagTrackHeader& header, bool replace) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const fs::file_type type = fs::symlink_status(path, ec).type();
      !replace && type != fs::file_type::not_found && type != fs::file_type::none)
    return Fail(path.string(), "already exists; not overwriting it");
  const fs::path folder = path.has_parent_path() ? path.parent_path() : ".";
  // Unnamed until its first frame; a filesystem without O_TMPFILE (FAT, some network ones) gets
  // a name at once (the path, or a unique one beside it when replacing), and Close() removes it
  // again if no frame came.
  bool named = false;
  fs::path temporary;
  int fd = ::open(folder.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0644);
  if (fd < 0 && (errno == EOPNOTSUPP || errno == EISDIR)) {
    named = true;
    constexpr int kNew = O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC;
    if (!replace)
      fd = ::open(path.c_str(), kNew, 0644);
    else if (auto name = GiveUniqueName(path, [&fd](const fs::path& n) {
               fd = ::open(n.c_str(), kNew, 0644);
               return fd >= 0;
             }))
      temporary = *std::move(name);
  }
  if (fd < 0)
    return Fail(path.string(), fmt::format("cannot create the file: {}", std::strerror(errno)));
  TagTrackWriter w(fd, path, std::move(temporary), named, replace);
  w.buffer_.assign(kMagic, kMagic + sizeof(kMagic));
  Out{w.buffer_}.Put(kVersion);
  w.buffer_.resize(w.buffer_.size() + kRecordHeaderBytes);
  const size_t at = w.buffer_.size();
  EncodeHeader(header, w.buffer_);
  SealRecord(w.buffer_, at);
  if (auto written = w.file_.Write(std::as_bytes(std::span(w.buffer_)), path.string()); !written)
    return Fail(path.string(), fmt::format("cannot write the header: {}", written.error().what));
  return w;
}

Result<void> TagTrackWriter::Name() {
  namespace fs = std::filesystem;
  if (auto synced = SyncFile(fd_, path_); !synced) return synced;
  if (!named_) {
    const std::string self = fmt::format("/proc/self/fd/{}", fd_);
    auto link = [&self](const fs::path& name) {
      return ::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) == 0;
    };
    if (!replace_) {
      if (!link(path_))
        return Fail(path_.string(), errno == EEXIST ? "already exists; not overwriting it"
                                                    : fmt::format("cannot name the file: {}",
                                                                  std::strerror(errno)));
    } else if (auto name = GiveUniqueName(path_, link)) {
      temporary_ = *std::move(name);
    } else {
      return Fail(path_.string(), fmt::format("cannot name the file: {}", std::strerror(errno)));
    }
    named_ = true;
  }
  if (temporary_.empty()) return SyncFolderOf(path_);
  // One rename over the old file: it is there whole until then.
  if (auto placed = RenameDurably(temporary_, path_); !placed) return placed;
  temporary_.clear();
  return {};
}

Result<void> TagTrackWriter::Append(const TagTrackFrame& frame) {
  if (auto put = Put(frame, false); !put) return std::unexpected(put.error());
  return {};
}

Result<Appended> TagTrackWriter::AppendOrDrop(const TagTrackFrame& frame) {
  return Put(frame, true);
}

Result<Appended> TagTrackWriter::Put(const TagTrackFrame& frame, bool drop_on_full) {
  buffer_.assign(kRecordHeaderBytes, 0);
  EncodeFrame(frame, buffer_);
  SealRecord(buffer_, kRecordHeaderBytes);
  const auto record = std::as_bytes(std::span(buffer_));
  Result<Appended> appended = Appended::kWritten;
  if (drop_on_full)
    appended = file_.Append(record, frame.stamp_ns, path_.string());
  else if (auto written = file_.Write(record, path_.string()); !written)
    appended = std::unexpected(written.error());
  if (!appended)
    return Fail(path_.string(),
                fmt::format("cannot write frame {}: {}", frame.frame, appended.error().what));
  if (*appended == Appended::kFull || *appended == Appended::kDropped) return appended;
  const std::int64_t now = SteadyNs();
  if (frames_++ == 0) {
    if (auto named = Name(); !named) return std::unexpected(named.error());
    synced_ns_ = now;
  } else if (double(now - synced_ns_) * 1e-9 >= kTagTrackSyncEveryS) {
    if (auto synced = SyncFile(fd_, path_); !synced) return std::unexpected(synced.error());
    synced_ns_ = now;
  }
  return appended;
}

Result<void> TagTrackWriter::Close() {
  if (fd_ < 0) return {};
  Result<void> done = frames_ > 0 ? SyncFile(fd_, path_) : Result<void>{};
  ::close(std::exchange(fd_, -1));
  // Nothing is left of a track without a frame, nor of one that never took its place.
  if (named_ && (frames_ == 0 || !temporary_.empty())) {
    std::error_code ec;
    std::filesystem::remove(temporary_.empty() ? path_ : temporary_, ec);
  }
  return done;
}

Result<TagTrack> ParseTagTrack(std::span<const std::uint8_t> bytes, const std::string& name) {
  if (bytes.size() < kFileHeaderBytes || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    return Fail(name, "not a tag track (no KOBITOTT magic at the start)");
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + sizeof(kMagic), 4);
  if (version != kVersion)
    return Fail(
        name, fmt::format("tag track version {} (this build reads version {})", version, kVersion));
  TagTrack track;
  int family_codes = 0;
  size_t at = kFileHeaderBytes;
  for (std::int64_t record = 0; at < bytes.size(); ++record) {
    const std::string where = fmt::format("{}: record {} (byte {})", name, record, at);
    const size_t left = bytes.size() - at;
    std::uint32_t len = 0, crc = 0;
    if (left >= kRecordHeaderBytes) {
      std::memcpy(&len, bytes.data() + at, 4);
      std::memcpy(&crc, bytes.data() + at + 4, 4);
      if (len > kMaxPayloadBytes)
        return Fail(where, fmt::format("length {} is not plausible", len));
    }
    if (record > 0 && std::all_of(bytes.begin() + std::ptrdiff_t(at), bytes.end(),
                                  [](std::uint8_t b) { return b == 0; })) {
      track.warning = fmt::format(
          "{}: the last {} bytes are zeros (a power cut while recording?); {} frames read", where,
          left, track.frames.size());
      break;
    }
    if (left < kRecordHeaderBytes || left - kRecordHeaderBytes < len) {
      if (record == 0) return Fail(where, "the header is cut off");
      if (auto corrupt = NotACutFrame(bytes.subspan(at + std::min(left, kRecordHeaderBytes)), len))
        return Fail(where, *corrupt);
      track.warning =
          fmt::format("{}: cut off after {} bytes (a crash while recording?); {} frames read",
                      where, left, track.frames.size());
      break;
    }
    const auto payload = bytes.subspan(at + kRecordHeaderBytes, len);
    if (Crc32(payload) != crc) return Fail(where, "checksum mismatch: the record is corrupt");
    In in{payload, 0, {}};
    std::string error;
    if (record == 0) {
      error = DecodeHeader(in, track.header, family_codes);
      if (error.empty())
        if (auto models = RecordedModels(track.header, where); !models)
          return std::unexpected(models.error());
    } else {
      TagTrackFrame f;
      error = DecodeFrame(in, track.header, family_codes, f);
      if (error.empty() && !track.frames.empty() && f.frame <= track.frames.back().frame)
        error =
            fmt::format("frame {} does not follow frame {}", f.frame, track.frames.back().frame);
      if (error.empty() && !track.frames.empty() && f.stamp_ns < track.frames.back().stamp_ns)
        error = fmt::format("stamp {} ns goes back in time", f.stamp_ns);
      if (error.empty()) track.frames.push_back(std::move(f));
    }
    if (error.empty() && in.at != payload.size())
      error = fmt::format("{} unread bytes at the end", payload.size() - in.at);
    if (!error.empty()) return Fail(where, error);
    at += kRecordHeaderBytes + len;
  }
  if (at == kFileHeaderBytes) return Fail(name, "no header record");
  return track;
}

Result<TagTrack> ReadTagTrack(const std::filesystem::path& path) {
  auto bytes = ReadRegularFile(path, kMaxTagTrackBytes);
  if (!bytes) return std::unexpected(bytes.error());
  return ParseTagTrack(
      std::span(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size()),
      path.string());
}

}  // namespace kobito::tracking
