// Runs the built `kobito` program (KOBITO_EXE, set by the test's CMake) as a user would, for the
// command-line tests: its exit code and everything it printed.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace kobito::test_support {

struct Output {
  int exit_code;
  std::string text;  // stdout and stderr
};

// `env` is put before the command, e.g. "ASAN_OPTIONS=detect_leaks=0".
inline Output RunKobito(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " + std::string(KOBITO_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) text.append(buf.data(), n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), text};
}

}  // namespace kobito::test_support
