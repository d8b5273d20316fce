// libFuzzer target for the tag-track reader (clang builds: the fuzz preset, scripts/fuzz):
//   tests/tracking/tag_track_fuzz -max_len=65536 CORPUS_DIR
#include <cstddef>
#include <cstdint>

#include "kobito/tracking/tag_track.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto track = kobito::tracking::ParseTagTrack({data, size}, "fuzz.ktt");
  (void)track;  // any input must give a track or an error, nothing else
  return 0;
}
