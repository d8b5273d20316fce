// The prop-drive protocol (docs/prop-drive-protocol.md): the documented bytes, round trips of every
// message, and each rejection class counted while the stream resynchronises on the next frame.
#include "kobito/propdrive/protocol.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

namespace kobito::propdrive::wire {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes Encode(const Message& m, std::uint32_t seq) {
  std::array<std::uint8_t, kMaxFrameBytes> buf;
  const std::size_t n = EncodeFrame(m, seq, buf);
  return Bytes(buf.begin(), buf.begin() + std::ptrdiff_t(n));
}

Bytes Raw(std::uint8_t version, std::uint8_t type, std::uint32_t seq, const Bytes& payload) {
  std::array<std::uint8_t, kMaxFrameBytes> buf;
  const std::size_t n = EncodeRawFrame(version, type, seq, payload, buf);
  return Bytes(buf.begin(), buf.begin() + std::ptrdiff_t(n));
}

Bytes Cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// Feeds `bytes` in pieces of `chunk` and collects what the decoder accepts.
std::vector<Frame> Decode(FrameDecoder& d, const Bytes& bytes, std::size_t chunk = 1 << 20) {
  std::vector<Frame> out;
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    std::span<const std::uint8_t> in(bytes.data() + at, std::min(chunk, bytes.size() - at));
    while (auto f = d.Next(in)) out.push_back(*f);
  }
  return out;
}

std::string Hex(const Bytes& b) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::uint8_t x : b) {
    if (!s.empty()) s += ' ';
    s += digits[x >> 4];
    s += digits[x & 15];
  }
  return s;
}

const Telemetry kTelemetry{.time_ms = 123456,
                           .x_um = -580000,
                           .y_um = 390000,
                           .vx_um_s = -300000,
                           .vy_um_s = 1,
                           .magnet_on = true,
                           .state = DeviceState::kMoving,
                           .faults = kFaultTravel | kFaultEndstop,
                           .ack_seq = 0xFFFFFFFFu,
                           .firmware = {1, 2, 513},
                           .rejected_frames = 65535};

TEST(PropProtocol, CrcIsIsoHdlcWithItsCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(Crc32IsoHdlc({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}),
            0xCBF43926u);
}

TEST(PropProtocol, FramesHaveTheDocumentedBytes) {
  // The examples of docs/prop-drive-protocol.md, checked against Python's zlib.crc32.
  EXPECT_EQ(Hex(Encode(Heartbeat{}, 1)), "4b 50 01 05 00 00 01 00 00 00 0b 9d ac d1");
  EXPECT_EQ(Hex(Encode(Hello{10}, 1)), "4b 50 01 01 02 00 01 00 00 00 0a 00 9a 4b b5 c9");
  EXPECT_EQ(Hex(Encode(Magnet{true}, 2)), "4b 50 01 03 01 00 02 00 00 00 01 ed d2 be 15");
  EXPECT_EQ(Hex(Encode(SetTarget{.x_um = 100000,
                                 .y_um = -50000,
                                 .speed_limit_um_s = 300000,
                                 .accel_limit_um_s2 = 1500000},
                       7)),
            "4b 50 01 02 18 00 07 00 00 00 a0 86 01 00 b0 3c ff ff 00 00 00 00 00 00 00 00 e0 93 "
            "04 00 60 e3 16 00 08 7c af 28");
  EXPECT_EQ(Hex(Encode(Telemetry{.time_ms = 1000,
                                 .x_um = 100000,
                                 .y_um = -50000,
                                 .magnet_on = true,
                                 .state = DeviceState::kReady,
                                 .ack_seq = 7,
                                 .firmware = {0, 1, 0}},
                       42)),
            "4b 50 01 82 22 00 2a 00 00 00 e8 03 00 00 a0 86 01 00 b0 3c ff ff 00 00 00 00 00 00 "
            "00 00 01 01 00 00 07 00 00 00 00 01 00 00 00 00 40 e3 0c 75");
}

TEST(PropProtocol, EveryMessageRoundTrips) {
  const std::vector<std::pair<Message, Receiver>> cases{
      {Hello{1000}, Receiver::kDevice},
      {SetTarget{std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max(),
                 -1, 1, 0xFFFFFFFFu, 0},
       Receiver::kDevice},
      {Magnet{false}, Receiver::kDevice},
      {Magnet{true}, Receiver::kDevice},
      {Stop{}, Receiver::kDevice},
      {Heartbeat{}, Receiver::kDevice},
      {HelloReply{.firmware = {255, 0, 65535},
                  .watchdog_ms = 200,
                  .stop_ms = 127,
                  .telemetry_period_ms = 5,
                  .travel_min_x_um = -600000,
                  .travel_min_y_um = -400000,
                  .travel_max_x_um = 600000,
                  .travel_max_y_um = 400000,
                  .max_speed_um_s = 500000,
                  .max_accel_um_s2 = 4000000},
       Receiver::kHost},
      {kTelemetry, Receiver::kHost},
  };
  std::uint32_t seq = 0xFFFFFFF0u;
  for (const auto& [m, receiver] : cases) {
    const Bytes bytes = Encode(m, ++seq);
    EXPECT_LE(bytes.size(), kMaxFrameBytes);
    const ParseResult r = ParseFrame(bytes, receiver);
    ASSERT_EQ(r.status, ParseResult::Status::kFrame) << Hex(bytes);
    EXPECT_EQ(r.size, bytes.size());
    EXPECT_EQ(r.frame->seq, seq);
    EXPECT_EQ(r.frame->message, m) << "type " << int(TypeOf(m));
  }
}

TEST(PropProtocol, StreamSplitAnywhereGivesTheSameFrames) {
  const Bytes stream = Cat({Encode(kTelemetry, 1), Encode(HelloReply{}, 2), Encode(kTelemetry, 3)});
  for (std::size_t chunk = 1; chunk <= stream.size(); ++chunk) {
    FrameDecoder d(Receiver::kHost);
    const auto frames = Decode(d, stream, chunk);
    ASSERT_EQ(frames.size(), 3u) << "chunk " << chunk;
    EXPECT_EQ(frames[2].seq, 3u);
    EXPECT_EQ(d.counters().rejected_total(), 0u);
    EXPECT_EQ(d.counters().garbage_bytes, 0u);
  }
}

TEST(PropProtocol, GarbageIsSkippedAndCounted) {
  FrameDecoder d(Receiver::kDevice);
  const Bytes garbage{0x00, 0xFF, 0x4B, 0x00, 0x4B, 0x4B, 0x13};  // lone and doubled 'K's
  const auto frames = Decode(d, Cat({garbage, Encode(Heartbeat{}, 1), garbage, Encode(Stop{}, 2)}));
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].message, Message(Stop{}));
  EXPECT_EQ(d.counters().garbage_bytes, 2 * garbage.size());
  EXPECT_EQ(d.counters().rejected_total(), 0u);
}

// A bad frame between two good ones: the bad one is counted under `why`, both good ones arrive.
void ExpectRejected(const Bytes& bad, Reject why, Receiver receiver = Receiver::kDevice) {
  FrameDecoder d(receiver);
  const Message good = receiver == Receiver::kDevice ? Message(Heartbeat{}) : Message(kTelemetry);
  const auto frames = Decode(d, Cat({Encode(good, 1), bad, Encode(good, 100)}));
  ASSERT_EQ(frames.size(), 2u) << RejectName(why) << ": " << Hex(bad);
  EXPECT_EQ(frames[1].seq, 100u);
  EXPECT_EQ(d.counters().count(why), 1u) << RejectName(why);
  EXPECT_EQ(d.counters().rejected_total(), 1u) << RejectName(why);
}

TEST(PropProtocol, TruncatedFrameIsRejected) {
  Bytes cut = Encode(SetTarget{.x_um = 5}, 2);
  cut.resize(cut.size() - 3);
  ExpectRejected(cut, Reject::kTruncated);
}

TEST(PropProtocol, PartialFrameAtEndOfStreamIsTruncated) {
  FrameDecoder d(Receiver::kDevice);
  Bytes cut = Encode(Magnet{true}, 1);
  cut.pop_back();
  EXPECT_TRUE(Decode(d, cut).empty());
  d.EndOfStream();
  EXPECT_EQ(d.counters().count(Reject::kTruncated), 1u);
}

TEST(PropProtocol, OversizedFrameIsRejected) {
  Bytes big = Raw(kProtocolVersion, std::uint8_t(FrameType::kHeartbeat), 2, {});
  big[4] = std::uint8_t(kMaxPayloadBytes + 1);  // declared length beyond the limit
  ExpectRejected(big, Reject::kOversized);
  Bytes huge = big;
  huge[5] = 0xFF;
  ExpectRejected(huge, Reject::kOversized);
}

TEST(PropProtocol, WrongCrcIsRejected) {
  Bytes bad = Encode(SetTarget{.x_um = 1000}, 2);
  bad[12] ^= 0x10;  // one bit of the payload
  ExpectRejected(bad, Reject::kBadCrc);
  Bytes bad_crc = Encode(Heartbeat{}, 2);
  bad_crc.back() ^= 0x01;
  ExpectRejected(bad_crc, Reject::kBadCrc);
}

TEST(PropProtocol, OutOfOrderFramesAreRejected) {
  FrameDecoder d(Receiver::kDevice);
  const auto frames = Decode(d, Cat({Encode(Heartbeat{}, 5), Encode(Heartbeat{}, 4),
                                     Encode(Heartbeat{}, 5), Encode(Heartbeat{}, 9)}));
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].seq, 9u);
  EXPECT_EQ(d.counters().count(Reject::kOutOfOrder), 2u);  // older, then a duplicate
  EXPECT_EQ(d.counters().lost_frames, 3u);                 // 6, 7 and 8 never came
}

TEST(PropProtocol, SequenceWrapsAround) {
  FrameDecoder d(Receiver::kHost);
  const auto frames = Decode(d, Cat({Encode(kTelemetry, 0xFFFFFFFFu), Encode(kTelemetry, 0)}));
  EXPECT_EQ(frames.size(), 2u);
  EXPECT_EQ(d.counters().rejected_total(), 0u);
}

TEST(PropProtocol, SessionStartResetsTheSequence) {
  FrameDecoder device(Receiver::kDevice);
  EXPECT_EQ(
      Decode(device, Cat({Encode(Heartbeat{}, 50), Encode(Hello{}, 3), Encode(Stop{}, 4)})).size(),
      3u);
  FrameDecoder host(Receiver::kHost);
  EXPECT_EQ(
      Decode(host, Cat({Encode(kTelemetry, 50), Encode(HelloReply{}, 1), Encode(kTelemetry, 2)}))
          .size(),
      3u);
  EXPECT_EQ(device.counters().rejected_total() + host.counters().rejected_total(), 0u);
}

TEST(PropProtocol, UnknownTypesAreRejected) {
  ExpectRejected(Raw(kProtocolVersion, 0x7E, 2, {}), Reject::kUnknownType);
  ExpectRejected(Raw(kProtocolVersion, 0xC0, 2, {}), Reject::kUnknownType);
  // A type of the other direction is just as unknown to this receiver.
  ExpectRejected(Encode(kTelemetry, 2), Reject::kUnknownType, Receiver::kDevice);
  ExpectRejected(Encode(Stop{}, 2), Reject::kUnknownType, Receiver::kHost);
}

TEST(PropProtocol, OtherVersionsAndBadPayloadsAreRejected) {
  ExpectRejected(Raw(2, std::uint8_t(FrameType::kHeartbeat), 2, {}), Reject::kBadVersion);
  ExpectRejected(Raw(kProtocolVersion, std::uint8_t(FrameType::kMagnet), 2, {2}),
                 Reject::kBadPayload);
  ExpectRejected(Raw(kProtocolVersion, std::uint8_t(FrameType::kSetTarget), 2, Bytes(23, 0)),
                 Reject::kBadPayload);
  ExpectRejected(Raw(kProtocolVersion, std::uint8_t(FrameType::kHeartbeat), 2, {0}),
                 Reject::kBadPayload);
  Bytes telemetry = Encode(kTelemetry, 0);
  Bytes payload(telemetry.begin() + kHeaderBytes, telemetry.end() - kCrcBytes);
  payload[21] = 7;  // device state beyond kStopping
  ExpectRejected(Raw(kProtocolVersion, std::uint8_t(FrameType::kTelemetry), 2, payload),
                 Reject::kBadPayload, Receiver::kHost);
}

}  // namespace
}  // namespace kobito::propdrive::wire
