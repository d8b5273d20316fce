// The prop-drive protocol (docs/prop-drive-protocol.md): frames between the host and the USB stage
// under the table, as pure functions over byte spans. Both ends use this code: the host driver
// (drive.hpp) and the simulated device (sim_device.hpp).
//
// A frame, all fields little-endian:
//   magic "KP" (0x4B 0x50) | version u8 | type u8 | payload length u16 | sequence u32 | payload |
//   CRC-32/ISO-HDLC u32 over every byte before it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <variant>

namespace kobito::propdrive::wire {

inline constexpr std::uint8_t kMagic0 = 0x4B;  // 'K'
inline constexpr std::uint8_t kMagic1 = 0x50;  // 'P'
inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::size_t kHeaderBytes = 10;
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr std::size_t kMaxPayloadBytes = 48;
// One frame fits one full-speed USB bulk packet (64 bytes).
inline constexpr std::size_t kMaxFrameBytes = kHeaderBytes + kMaxPayloadBytes + kCrcBytes;
// The device moves a SET_TARGET's point on with its velocity for at most this long.
inline constexpr int kExtrapolateMs = 50;

// CRC-32/ISO-HDLC (the zlib/Ethernet CRC): polynomial 0x04C11DB7 reflected, init 0xFFFFFFFF,
// final XOR 0xFFFFFFFF; "123456789" gives 0xCBF43926.
std::uint32_t Crc32IsoHdlc(std::span<const std::uint8_t> bytes);

enum class FrameType : std::uint8_t {
  // host -> device
  kHello = 0x01,
  kSetTarget = 0x02,
  kMagnet = 0x03,
  kStop = 0x04,
  kHeartbeat = 0x05,
  // device -> host
  kHelloReply = 0x81,
  kTelemetry = 0x82,
};

struct FirmwareVersion {
  std::uint8_t major = 0, minor = 0;
  std::uint16_t patch = 0;
  bool operator==(const FirmwareVersion&) const = default;
};

// Device fault flags (Telemetry::faults).
enum FaultFlag : std::uint16_t {
  kFaultWatchdog = 1u << 0,  // heartbeats stopped: stage stopped, magnet off; latched until HELLO
  kFaultTravel = 1u << 1,    // the last target was outside the travel and was clamped to it
  kFaultEndstop = 1u << 2,   // a limit switch is pressed
  kFaultDriver = 1u << 3,    // motor driver fault (stall, over-current); latched until HELLO
  kFaultOvertemp = 1u << 4,  // magnet or driver too hot: the magnet is forced off
  kFaultNotHomed = 1u << 5,  // no position reference: SET_TARGET is refused
};

enum class DeviceState : std::uint8_t { kIdle = 0, kReady = 1, kMoving = 2, kStopping = 3 };

// host -> device. Positions are in the stage frame, micrometres; velocities µm/s.
struct Hello {
  std::uint16_t telemetry_period_ms = 10;  // asked for; the device clamps it to 5..1000
  bool operator==(const Hello&) const = default;
};
struct SetTarget {
  std::int32_t x_um = 0, y_um = 0;
  // The target's own velocity: the device follows target + v * age for kExtrapolateMs, then holds.
  std::int32_t vx_um_s = 0, vy_um_s = 0;
  std::uint32_t speed_limit_um_s = 0;   // the stage moves no faster than this
  std::uint32_t accel_limit_um_s2 = 0;  // nor accelerates harder than this
  bool operator==(const SetTarget&) const = default;
};
struct Magnet {
  bool on = false;
  bool operator==(const Magnet&) const = default;
};
struct Stop {
  bool operator==(const Stop&) const = default;
};
struct Heartbeat {
  bool operator==(const Heartbeat&) const = default;
};

// device -> host.
struct HelloReply {
  FirmwareVersion firmware;
  std::uint16_t watchdog_ms = 200;  // no valid host frame for this long: the device stops
  std::uint16_t stop_ms = 250;      // after the watchdog trips, the stage is at rest within this
  std::uint16_t telemetry_period_ms = 10;  // the period the device will use
  std::int32_t travel_min_x_um = 0, travel_min_y_um = 0;
  std::int32_t travel_max_x_um = 0, travel_max_y_um = 0;
  std::uint32_t max_speed_um_s = 0, max_accel_um_s2 = 0;
  bool operator==(const HelloReply&) const = default;
};
struct Telemetry {
  std::uint32_t time_ms = 0;  // device uptime
  std::int32_t x_um = 0, y_um = 0;
  std::int32_t vx_um_s = 0, vy_um_s = 0;
  bool magnet_on = false;
  DeviceState state = DeviceState::kIdle;
  std::uint16_t faults = 0;   // FaultFlag bits
  std::uint32_t ack_seq = 0;  // sequence number of the last host frame the device accepted
  FirmwareVersion firmware;
  std::uint16_t rejected_frames = 0;  // host frames the device rejected since power-up (wraps)
  bool operator==(const Telemetry&) const = default;
};

using Message = std::variant<Hello, SetTarget, Magnet, Stop, Heartbeat, HelloReply, Telemetry>;

FrameType TypeOf(const Message& m);

struct Frame {
  std::uint32_t seq = 0;
  Message message;
};

// Writes `m` as one frame numbered `seq` into `out`; returns the frame's size in bytes.
std::size_t EncodeFrame(const Message& m, std::uint32_t seq,
                        std::span<std::uint8_t, kMaxFrameBytes> out);
// Any header and payload with a correct CRC: for tests and tools that need frames the encoder
// would never write. Asserts payload.size() <= kMaxPayloadBytes.
std::size_t EncodeRawFrame(std::uint8_t version, std::uint8_t type, std::uint32_t seq,
                           std::span<const std::uint8_t> payload,
                           std::span<std::uint8_t, kMaxFrameBytes> out);

// Why a frame was rejected; each has a counter in DecoderCounters.
enum class Reject : std::uint8_t {
  kTruncated,    // cut short: a new frame's header began inside it, or the stream ended
  kOversized,    // declared payload longer than kMaxPayloadBytes
  kBadCrc,       // CRC mismatch
  kBadVersion,   // protocol version other than kProtocolVersion
  kUnknownType,  // not a type this receiver accepts (including the other direction's)
  kBadPayload,   // payload length wrong for its type, or a field out of its range
  kOutOfOrder,   // sequence number not after the last accepted one
};
inline constexpr std::size_t kRejectKinds = 7;
const char* RejectName(Reject r);  // "truncated", "oversized", ...

enum class Receiver { kHost, kDevice };  // who reads: decides the accepted types

struct ParseResult {
  enum class Status { kFrame, kNeedMore, kNoMagic, kReject };
  Status status = Status::kNeedMore;
  Reject reason = Reject::kBadCrc;  // when kReject
  std::size_t size = 0;             // bytes of the frame (kFrame, and kReject after the CRC)
  std::optional<Frame> frame;       // when kFrame
};

// One frame at the start of `bytes`, without a sequence check (that needs the stream's history):
// kNoMagic when `bytes` does not start with the magic, kNeedMore when it ends before the frame.
ParseResult ParseFrame(std::span<const std::uint8_t> bytes, Receiver receiver);

struct DecoderCounters {
  std::array<std::uint64_t, kRejectKinds> rejected{};
  std::uint64_t accepted = 0;
  std::uint64_t garbage_bytes = 0;  // skipped while looking for a frame start
  std::uint64_t lost_frames = 0;    // gaps in the sequence numbers of accepted frames

  std::uint64_t count(Reject r) const { return rejected[std::size_t(r)]; }
  std::uint64_t rejected_total() const;
};

// Frames out of a byte stream that may be split anywhere, carry garbage, lose or corrupt bytes.
// After a bad frame it resynchronises on the next magic. Sequence numbers must increase (mod 2^32)
// except at the session start (HELLO for the device, HELLO_REPLY for the host), which sets them.
// Fixed-size state, no allocation.
class FrameDecoder {
 public:
  explicit FrameDecoder(Receiver receiver) : receiver_(receiver) {}

  // Takes bytes from the front of `input` until a frame is accepted (returned) or `input` is
  // used up (nullopt; a partial frame is kept for the next call).
  std::optional<Frame> Next(std::span<const std::uint8_t>& input);
  // The stream ended (link closed): a partial frame counts as truncated.
  void EndOfStream();
  // A new connection: forget pending bytes and the sequence; counters are kept.
  void Reset();
  const DecoderCounters& counters() const { return counters_; }

 private:
  void Drop(std::size_t n);  // remove n pending bytes, then skip to the next magic candidate
  Receiver receiver_;
  std::array<std::uint8_t, kMaxFrameBytes> pending_{};
  std::size_t pending_size_ = 0;
  std::optional<std::uint32_t> last_seq_;
  DecoderCounters counters_;
};

}  // namespace kobito::propdrive::wire
