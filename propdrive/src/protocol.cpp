#include "kobito/propdrive/protocol.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>
#include <numeric>

namespace kobito::propdrive::wire {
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

// Each message's fields in wire order: one list serves writing, reading and sizing the payload
// (docs/prop-drive-protocol.md's tables are in this order).
template <class IO>
constexpr void Fields(IO& io, Hello& m) {
  io(m.telemetry_period_ms);
}
template <class IO>
constexpr void Fields(IO& io, SetTarget& m) {
  io(m.x_um, m.y_um, m.vx_um_s, m.vy_um_s, m.speed_limit_um_s, m.accel_limit_um_s2);
}
template <class IO>
constexpr void Fields(IO& io, Magnet& m) {
  io(m.on);
}
template <class IO>
constexpr void Fields(IO&, Stop&) {}
template <class IO>
constexpr void Fields(IO&, Heartbeat&) {}
template <class IO>
constexpr void Fields(IO& io, HelloReply& m) {
  io(m.firmware, m.watchdog_ms, m.stop_ms, m.telemetry_period_ms, m.travel_min_x_um,
     m.travel_min_y_um, m.travel_max_x_um, m.travel_max_y_um, m.max_speed_um_s, m.max_accel_um_s2);
}
template <class IO>
constexpr void Fields(IO& io, Telemetry& m) {
  io(m.time_ms, m.x_um, m.y_um, m.vx_um_s, m.vy_um_s, m.magnet_on, m.state, m.faults, m.ack_seq,
     m.firmware, m.rejected_frames);
}

// Bytes on the wire: integers little-endian, bool and DeviceState one byte, a version 4.
template <class T>
constexpr std::size_t WireBytes() {
  if constexpr (std::is_same_v<T, FirmwareVersion>)
    return 4;
  else
    return sizeof(T);
}

// The payload's size, which every type has exactly one of.
struct Sizer {
  std::size_t n = 0;
  template <class... T>
  constexpr void operator()(const T&...) {
    n += (std::size_t{0} + ... + WireBytes<T>());
  }
};
template <class M>
constexpr std::size_t PayloadBytes() {
  Sizer s;
  M m{};
  Fields(s, m);
  return s.n;
}
// The sizes docs/prop-drive-protocol.md gives; each within a frame.
static_assert(PayloadBytes<Hello>() == 2 && PayloadBytes<SetTarget>() == 24 &&
              PayloadBytes<Magnet>() == 1 && PayloadBytes<Stop>() == 0 &&
              PayloadBytes<HelloReply>() == 34 && PayloadBytes<Telemetry>() == 34 &&
              34 <= kMaxPayloadBytes);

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
  template <class... T>
  void operator()(const T&... v) {
    (Put(v), ...);
  }
  std::size_t size() const { return n_; }

 private:
  void Put(std::uint8_t v) { U8(v); }
  void Put(bool v) { U8(v ? 1 : 0); }
  void Put(DeviceState v) { U8(std::uint8_t(v)); }
  void Put(std::uint16_t v) { U16(v); }
  void Put(std::uint32_t v) { U32(v); }
  void Put(std::int32_t v) { U32(std::uint32_t(v)); }
  void Put(const FirmwareVersion& f) { (*this)(f.major, f.minor, f.patch); }

  std::span<std::uint8_t> out_;
  std::size_t n_ = 0;
};

// Reads a payload of the right size; a bool other than 0/1 or an unknown device state marks it
// bad (ok() false).
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  template <class... T>
  void operator()(T&... v) {
    (Get(v), ...);
  }
  bool ok() const { return ok_; }

 private:
  std::uint8_t U8() { return in_[n_++]; }
  void Get(std::uint8_t& v) { v = U8(); }
  void Get(bool& v) {
    const std::uint8_t b = U8();
    ok_ &= b <= 1;
    v = b == 1;
  }
  void Get(DeviceState& v) {
    const std::uint8_t b = U8();
    ok_ &= b <= std::uint8_t(DeviceState::kStopping);
    v = DeviceState(b);
  }
  void Get(std::uint16_t& v) {
    const std::uint16_t lo = U8();
    v = std::uint16_t(lo | (std::uint16_t(U8()) << 8));
  }
  void Get(std::uint32_t& v) {
    std::uint16_t lo = 0, hi = 0;
    Get(lo);
    Get(hi);
    v = lo | (std::uint32_t(hi) << 16);
  }
  void Get(std::int32_t& v) {
    std::uint32_t u = 0;
    Get(u);
    v = std::int32_t(u);
  }
  void Get(FirmwareVersion& f) { (*this)(f.major, f.minor, f.patch); }

  std::span<const std::uint8_t> in_;
  std::size_t n_ = 0;
  bool ok_ = true;
};

std::size_t WritePayload(const Message& m, std::span<std::uint8_t> out) {
  Writer w(out);
  std::visit(
      [&w](auto v) {  // a copy: Fields takes the message to read into as well
        Fields(w, v);
      },
      m);
  return w.size();
}

template <class M>
std::variant<Message, Reject> Decode(std::span<const std::uint8_t> p) {
  if (p.size() != PayloadBytes<M>()) return Reject::kBadPayload;
  M m;
  Reader r(p);
  Fields(r, m);
  if (!r.ok()) return Reject::kBadPayload;
  return m;
}

// The message of a frame whose CRC is good, or the reason it is not acceptable.
std::variant<Message, Reject> ReadPayload(std::uint8_t type, std::span<const std::uint8_t> p,
                                          Receiver receiver) {
  const bool host_type = type < 0x80;
  if (host_type != (receiver == Receiver::kDevice)) return Reject::kUnknownType;
  switch (FrameType(type)) {
    case FrameType::kHello:
      return Decode<Hello>(p);
    case FrameType::kSetTarget:
      return Decode<SetTarget>(p);
    case FrameType::kMagnet:
      return Decode<Magnet>(p);
    case FrameType::kStop:
      return Decode<Stop>(p);
    case FrameType::kHeartbeat:
      return Decode<Heartbeat>(p);
    case FrameType::kHelloReply:
      return Decode<HelloReply>(p);
    case FrameType::kTelemetry:
      return Decode<Telemetry>(p);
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

}  // namespace kobito::propdrive::wire
