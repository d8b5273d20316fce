// The driver of a fuzz target's corpus replay (tests/CMakeLists.txt, kobito_fuzz): runs the
// target's LLVMFuzzerTestOneInput once on every file under the folders given, as libFuzzer would
// on its corpus, so the debug build's ASan+UBSan check the seed and regression inputs without
// libFuzzer. Exit 0 when every input ran; a crash aborts; exit 2 for a missing or empty folder.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  std::size_t total = 0;
  for (int a = 1; a < argc; ++a) {
    std::error_code ec;
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(argv[a], ec))
      if (e.is_regular_file()) files.push_back(e.path());
    if (ec || files.empty()) {
      std::fprintf(stderr, "%s: %s\n", argv[a], ec ? ec.message().c_str() : "no inputs");
      return 2;
    }
    std::ranges::sort(files);  // a stable order, so a failure repeats
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
      std::fprintf(stderr, "%s (%zu bytes)\n", f.c_str(), bytes.size());
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    }
    total += files.size();
  }
  std::printf("replayed %zu inputs\n", total);
  return 0;
}
