// For fuzz targets whose parser reads a file by path (the TOML loaders, OpenCV's FileStorage,
// tinygltf): a folder of this process's own, removed at exit, to write each input into.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace kobito::fuzz {

// <temp>/kobito-fuzz-<pid>/, created on first use (libFuzzer's -fork and -jobs workers each get
// their own).
inline const std::filesystem::path& ScratchDir() {
  struct Dir {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("kobito-fuzz-" + std::to_string(::getpid()));
    Dir() {
      std::filesystem::remove_all(path);
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

// Replaces the content of `file` with the input, in place (hard links to it see the new bytes).
inline void WriteInput(const std::filesystem::path& file, const std::uint8_t* data,
                       std::size_t size) {
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace kobito::fuzz
