// libFuzzer target for the prop-drive frame decoder (clang builds: the fuzz preset, scripts/fuzz):
//   tests/propdrive/protocol_fuzz -max_len=4096 CORPUS_DIR
// The first byte picks the receiver and how the rest is split into reads; any input must give
// frames or counted rejections, and every accepted frame must re-encode to the same message.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "kobito/propdrive/protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace p = kobito::propdrive::wire;
  if (size == 0) return 0;
  const p::Receiver receiver = (data[0] & 1) ? p::Receiver::kHost : p::Receiver::kDevice;
  const std::size_t chunk = 1 + data[0] / 2;
  const std::span<const std::uint8_t> stream(data + 1, size - 1);
  p::FrameDecoder decoder(receiver);
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    std::span<const std::uint8_t> in = stream.subspan(at, std::min(chunk, stream.size() - at));
    while (auto f = decoder.Next(in)) {
      std::array<std::uint8_t, p::kMaxFrameBytes> buf;
      const std::size_t n = p::EncodeFrame(f->message, f->seq, buf);
      const p::ParseResult again = p::ParseFrame(std::span(buf.data(), n), receiver);
      if (again.status != p::ParseResult::Status::kFrame || !(again.frame->message == f->message))
        std::abort();
    }
  }
  decoder.EndOfStream();
  (void)p::ParseFrame(stream, receiver);
  return 0;
}
