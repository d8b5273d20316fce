#include <algorithm>
#include <cassert>
#include <cstring>
#include <numeric>

#include "kobito/runtime/prop_drive_protocol.hpp"

namespace kobito::runtime::prop {
namespace {

constexpr std::array<std::uint32_t, 256> MakeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = MakeCrcTable();

// Little-endian field writer and reader over a payload.
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  void U8(std::uint8_t v) { out_[n_++] = v; }
  void U16(std::uint16_t v) {
    U8(std::uint8_t(v));
    U8(std::uint8_t(v >> 8));
  }
  void U32(std::uint32_t v) {
    U16(std::uint16_t(v));
    U16(std::uint16_t(v >> 16));
  }
  void I32(std::int32_t v) { U32(std::uint32_t(v)); }
  void Version(const FirmwareVersion& f) {
    U8(f.major);
    U8(f.minor);
    U16(f.patch);
  }
  std::size_t size() const { return n_; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t n_ = 0;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t U8() { return in_[n_++]; }
  std::uint16_t U16() {
    const std::uint16_t lo = U8();
    return std::uint16_t(lo | (std::uint16_t(U8()) << 8));
  }
  std::uint32_t U32() {
    const std::uint32_t lo = U16();
    return lo | (std::uint32_t(U16()) << 16);
  }
  std::int32_t I32() { return std::int32_t(U32()); }
  FirmwareVersion Version() {
    FirmwareVersion f;
    f.major = U8();
    f.minor = U8();
    f.patch = U16();
    return f;
  }
  // A 0/1 byte; anything else marks the payload bad.
  bool Bool() {
    const std::uint8_t b = U8();
    if (b > 1) ok_ = false;
    return b == 1;
  }
  bool ok() const { return ok_; }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t n_ = 0;
  bool ok_ = true;
};

// Payload sizes; every type has exactly one.
constexpr std::size_t kHelloBytes = 2, kSetTargetBytes = 24, kMagnetBytes = 1, kEmptyBytes = 0,
                      kHelloReplyBytes = 34, kTelemetryBytes = 34;

std::size_t WritePayload(const Message& m, std::span<std::uint8_t> out) {
  Writer w(out);
  std::visit(
      [&w](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, Hello>) {
          w.U16(v.telemetry_period_ms);
        } else if constexpr (std::is_same_v<T, SetTarget>) {
          w.I32(v.x_um);
          w.I32(v.y_um);
          w.I32(v.vx_um_s);
          w.I32(v.vy_um_s);
          w.U32(v.speed_limit_um_s);
          w.U32(v.accel_limit_um_s2);
        } else if constexpr (std::is_same_v<T, Magnet>) {
          w.U8(v.on ? 1 : 0);
        } else if constexpr (std::is_same_v<T, HelloReply>) {
          w.Version(v.firmware);
          w.U16(v.watchdog_ms);
          w.U16(v.stop_ms);
          w.U16(v.telemetry_period_ms);
          w.I32(v.travel_min_x_um);
          w.I32(v.travel_min_y_um);
          w.I32(v.travel_max_x_um);
          w.I32(v.travel_max_y_um);
          w.U32(v.max_speed_um_s);
          w.U32(v.max_accel_um_s2);
        } else if constexpr (std::is_same_v<T, Telemetry>) {
          w.U32(v.time_ms);
          w.I32(v.x_um);
          w.I32(v.y_um);
          w.I32(v.vx_um_s);
          w.I32(v.vy_um_s);
          w.U8(v.magnet_on ? 1 : 0);
          w.U8(std::uint8_t(v.state));
          w.U16(v.faults);
          w.U32(v.ack_seq);
          w.Version(v.firmware);
          w.U16(v.rejected_frames);
        }  // Stop, Heartbeat: empty
      },
      m);
  return w.size();
}

// The message of a frame whose CRC is good, or the reason it is not acceptable.
std::variant<Message, Reject> ReadPayload(std::uint8_t type, std::span<const std::uint8_t> p,
                                          Receiver receiver) {
  auto sized = [&p](std::size_t n) { return p.size() == n; };
  Reader r(p);
  const bool host_type = type < 0x80;
  if (host_type != (receiver == Receiver::kDevice)) return Reject::kUnknownType;
  switch (FrameType(type)) {
    case FrameType::kHello: {
      if (!sized(kHelloBytes)) return Reject::kBadPayload;
      return Hello{r.U16()};
    }
    case FrameType::kSetTarget: {
      if (!sized(kSetTargetBytes)) return Reject::kBadPayload;
      SetTarget t;
      t.x_um = r.I32();
      t.y_um = r.I32();
      t.vx_um_s = r.I32();
      t.vy_um_s = r.I32();
      t.speed_limit_um_s = r.U32();
      t.accel_limit_um_s2 = r.U32();
      return t;
    }
    case FrameType::kMagnet: {
      if (!sized(kMagnetBytes)) return Reject::kBadPayload;
      const Magnet m{r.Bool()};
      if (!r.ok()) return Reject::kBadPayload;
      return m;
    }
    case FrameType::kStop:
      if (!sized(kEmptyBytes)) return Reject::kBadPayload;
      return Stop{};
    case FrameType::kHeartbeat:
      if (!sized(kEmptyBytes)) return Reject::kBadPayload;
      return Heartbeat{};
    case FrameType::kHelloReply: {
      if (!sized(kHelloReplyBytes)) return Reject::kBadPayload;
      HelloReply h;
      h.firmware = r.Version();
      h.watchdog_ms = r.U16();
      h.stop_ms = r.U16();
      h.telemetry_period_ms = r.U16();
      h.travel_min_x_um = r.I32();
      h.travel_min_y_um = r.I32();
      h.travel_max_x_um = r.I32();
      h.travel_max_y_um = r.I32();
      h.max_speed_um_s = r.U32();
      h.max_accel_um_s2 = r.U32();
      return h;
    }
    case FrameType::kTelemetry: {
      if (!sized(kTelemetryBytes)) return Reject::kBadPayload;
      Telemetry t;
      t.time_ms = r.U32();
      t.x_um = r.I32();
      t.y_um = r.I32();
      t.vx_um_s = r.I32();
      t.vy_um_s = r.I32();
      t.magnet_on = r.Bool();
      const std::uint8_t state = r.U8();
      if (state > std::uint8_t(DeviceState::kStopping)) return Reject::kBadPayload;
      t.state = DeviceState(state);
      t.faults = r.U16();
      t.ack_seq = r.U32();
      t.firmware = r.Version();
      t.rejected_frames = r.U16();
      if (!r.ok()) return Reject::kBadPayload;
      return t;
    }
  }
  return Reject::kUnknownType;
}

std::uint16_t Le16(const std::uint8_t* b) { return std::uint16_t(b[0] | (b[1] << 8)); }
std::uint32_t Le32(const std::uint8_t* b) {
  return std::uint32_t(b[0]) | (std::uint32_t(b[1]) << 8) | (std::uint32_t(b[2]) << 16) |
         (std::uint32_t(b[3]) << 24);
}

bool IsSessionStart(FrameType t, Receiver receiver) {
  return t == (receiver == Receiver::kDevice ? FrameType::kHello : FrameType::kHelloReply);
}

}  // namespace

std::uint32_t Crc32IsoHdlc(std::span<const std::uint8_t> bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

FrameType TypeOf(const Message& m) {
  constexpr std::array<FrameType, std::variant_size_v<Message>> kTypes{
      FrameType::kHello,     FrameType::kSetTarget,  FrameType::kMagnet,   FrameType::kStop,
      FrameType::kHeartbeat, FrameType::kHelloReply, FrameType::kTelemetry};
  return kTypes[m.index()];
}

std::size_t EncodeRawFrame(std::uint8_t version, std::uint8_t type, std::uint32_t seq,
                           std::span<const std::uint8_t> payload,
                           std::span<std::uint8_t, kMaxFrameBytes> out) {
  assert(payload.size() <= kMaxPayloadBytes);
  Writer w(out);
  w.U8(kMagic0);
  w.U8(kMagic1);
  w.U8(version);
  w.U8(type);
  w.U16(std::uint16_t(payload.size()));
  w.U32(seq);
  for (std::uint8_t b : payload) w.U8(b);
  const std::size_t n = w.size();
  w.U32(Crc32IsoHdlc(std::span<const std::uint8_t>(out.data(), n)));
  return w.size();
}

std::size_t EncodeFrame(const Message& m, std::uint32_t seq,
                        std::span<std::uint8_t, kMaxFrameBytes> out) {
  std::array<std::uint8_t, kMaxPayloadBytes> payload;
  const std::size_t n = WritePayload(m, payload);
  return EncodeRawFrame(kProtocolVersion, std::uint8_t(TypeOf(m)), seq,
                        std::span<const std::uint8_t>(payload.data(), n), out);
}

const char* RejectName(Reject r) {
  constexpr std::array<const char*, kRejectKinds> kNames{
      "truncated",    "oversized",   "bad CRC",     "bad version",
      "unknown type", "bad payload", "out of order"};
  return kNames[std::size_t(r)];
}

std::uint64_t DecoderCounters::rejected_total() const {
  return std::accumulate(rejected.begin(), rejected.end(), std::uint64_t{0});
}

ParseResult ParseFrame(std::span<const std::uint8_t> bytes, Receiver receiver) {
  using S = ParseResult::Status;
  auto result = [](S status, Reject reason = Reject::kBadCrc, std::size_t size = 0) {
    ParseResult r;
    r.status = status;
    r.reason = reason;
    r.size = size;
    return r;
  };
  if (bytes.empty()) return result(S::kNeedMore);
  if (bytes[0] != kMagic0 || (bytes.size() > 1 && bytes[1] != kMagic1)) return result(S::kNoMagic);
  if (bytes.size() < kHeaderBytes) return result(S::kNeedMore);
  const std::size_t length = Le16(&bytes[4]);
  if (length > kMaxPayloadBytes) return result(S::kReject, Reject::kOversized);
  const std::size_t size = kHeaderBytes + length + kCrcBytes;
  if (bytes.size() < size) return result(S::kNeedMore);
  if (Crc32IsoHdlc(bytes.first(size - kCrcBytes)) != Le32(&bytes[size - kCrcBytes]))
    return result(S::kReject, Reject::kBadCrc, size);
  if (bytes[2] != kProtocolVersion) return result(S::kReject, Reject::kBadVersion, size);
  auto message = ReadPayload(bytes[3], bytes.subspan(kHeaderBytes, length), receiver);
  if (const Reject* why = std::get_if<Reject>(&message)) return result(S::kReject, *why, size);
  ParseResult r = result(S::kFrame, Reject::kBadCrc, size);
  r.frame = Frame{Le32(&bytes[6]), std::get<Message>(std::move(message))};
  return r;
}

void FrameDecoder::Drop(std::size_t n) {
  n = std::min(n, pending_size_);
  std::size_t skip = n;
  // Anything before the next magic byte cannot start a frame.
  while (skip < pending_size_ && pending_[skip] != kMagic0) ++skip;
  counters_.garbage_bytes += skip - n;
  std::memmove(pending_.data(), pending_.data() + skip, pending_size_ - skip);
  pending_size_ -= skip;
}

std::optional<Frame> FrameDecoder::Next(std::span<const std::uint8_t>& input) {
  using S = ParseResult::Status;
  for (;;) {
    if (pending_size_ == 0) {
      while (!input.empty() && input[0] != kMagic0) {
        ++counters_.garbage_bytes;
        input = input.subspan(1);
      }
    }
    // Parse what is pending; take one more byte whenever it needs more.
    const ParseResult r = ParseFrame(std::span(pending_.data(), pending_size_), receiver_);
    if (r.status == S::kNeedMore) {
      if (input.empty()) return std::nullopt;
      pending_[pending_size_++] = input[0];
      input = input.subspan(1);
      continue;
    }
    if (r.status == S::kNoMagic) {
      Drop(1);
      ++counters_.garbage_bytes;
      continue;
    }
    if (r.status == S::kReject) {
      Reject why = r.reason;
      if (why == Reject::kBadCrc || why == Reject::kOversized) {
        // The header cannot be trusted: resynchronise on the next magic inside it. If a
        // plausible header starts there, this frame was cut short by the next one.
        for (std::size_t k = 1; k + 2 < pending_size_; ++k)
          if (pending_[k] == kMagic0 && pending_[k + 1] == kMagic1 &&
              pending_[k + 2] == kProtocolVersion) {
            if (why == Reject::kBadCrc) why = Reject::kTruncated;
            break;
          }
        ++counters_.rejected[std::size_t(why)];
        Drop(1);
      } else {
        ++counters_.rejected[std::size_t(why)];
        Drop(r.size);  // the CRC held: the frame's extent is known
      }
      continue;
    }
    const Frame& f = *r.frame;
    Drop(r.size);
    const bool restart = IsSessionStart(TypeOf(f.message), receiver_);
    if (!restart && last_seq_) {
      const std::uint32_t step = f.seq - *last_seq_;
      if (std::int32_t(step) <= 0) {
        ++counters_.rejected[std::size_t(Reject::kOutOfOrder)];
        continue;
      }
      counters_.lost_frames += step - 1;
    }
    last_seq_ = f.seq;
    ++counters_.accepted;
    return f;
  }
}

void FrameDecoder::EndOfStream() {
  if (pending_size_ > 0) ++counters_.rejected[std::size_t(Reject::kTruncated)];
  pending_size_ = 0;
}

void FrameDecoder::Reset() {
  pending_size_ = 0;
  last_seq_.reset();
}

}  // namespace kobito::runtime::prop
