#include "kobito/runtime/logger.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <mutex>

#include "kobito/config/record_file.hpp"
#include "kobito/runtime/frame_timing.hpp"

namespace kobito::runtime {
namespace {

bool WriteAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    bytes.remove_prefix(size_t(n));
  }
  return true;
}

}  // namespace

struct Logger::Impl {
  bool console = true;
  std::filesystem::path file;
  std::int64_t max_bytes = 0;
  int keep = 0;
  int fd = -1;
  RecordFile records;     // the current file's end
  std::int64_t lost = 0;  // lines not written to the file because the disk was full
  std::mutex mutex;

  // Opens (appending to) the log file; false with errno set on failure.
  bool OpenFile() {
    fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) return false;
    struct stat st {};
    records = RecordFile(fd, ::fstat(fd, &st) == 0 ? std::int64_t(st.st_size) : 0);
    return true;
  }

  std::filesystem::path Numbered(int i) const {
    return std::filesystem::path(file.string() + "." + std::to_string(i));
  }

  // FILE.(keep-1) -> FILE.keep, ..., FILE -> FILE.1, then a fresh FILE.
  void Rotate() {
    ::close(fd);
    fd = -1;
    std::error_code ec;
    if (keep == 0) {
      std::filesystem::remove(file, ec);
    } else {
      std::filesystem::remove(Numbered(keep), ec);
      for (int i = keep - 1; i >= 1; --i) std::filesystem::rename(Numbered(i), Numbered(i + 1), ec);
      std::filesystem::rename(file, Numbered(1), ec);
    }
    if (!OpenFile()) Lose(std::strerror(errno));
  }

  // The file failed: said once on the console, which goes on alone.
  void Lose(std::string_view reason) {
    const std::string line = fmt::format("kobito: log file {}: {}; logging to the console only\n",
                                         file.string(), reason);
    WriteAll(STDERR_FILENO, line);
  }
};

Logger::Logger(LogLevel level) : Logger(level, std::make_unique<Impl>()) {}

Logger::Logger(LogLevel level, std::unique_ptr<Impl> impl)
    : level_(level), impl_(std::move(impl)) {}

Logger::~Logger() {
  if (impl_ && impl_->fd >= 0) ::close(impl_->fd);
}
Logger::Logger(Logger&&) noexcept = default;
Logger& Logger::operator=(Logger&&) noexcept = default;

Result<Logger> Logger::Open(const LogDef& def, bool console) {
  auto impl = std::make_unique<Impl>();
  impl->console = console;
  impl->file = def.file;
  impl->max_bytes = def.max_file_bytes;
  impl->keep = def.keep_files;
  std::error_code ec;
  const std::filesystem::path folder = def.file.parent_path();
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  if (ec) return Fail(folder.string(), "cannot create the log folder: " + ec.message());
  if (!impl->OpenFile())
    return Fail(def.file.string(),
                std::string("cannot open the log file: ") + std::strerror(errno));
  return Logger(def.level, std::move(impl));
}

const std::filesystem::path& Logger::file() const { return impl_->file; }

void Logger::Write(LogLevel level, std::string_view text) {
  static constexpr std::array<const char*, 4> kNames{"debug", "info ", "warn ", "error"};
  // Wall-clock time for the reader of the log; nothing simulated depends on it.
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const int ms = int(
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm local{};
  localtime_r(&seconds, &local);
  std::array<char, kMaxLine + 64> line;
  const auto r = fmt::format_to_n(
      line.data(), line.size() - 1, "{:04}-{:02}-{:02} {:02}:{:02}:{:02}.{:03} {} {}",
      local.tm_year + 1900, local.tm_mon + 1, local.tm_mday, local.tm_hour, local.tm_min,
      local.tm_sec, ms, kNames[size_t(level)], text);
  size_t n = std::min(r.size, line.size() - 1);
  line[n++] = '\n';
  const std::string_view bytes(line.data(), n);

  std::lock_guard lock(impl_->mutex);
  if (impl_->console) WriteAll(STDERR_FILENO, bytes);
  if (impl_->fd < 0) return;
  const std::int64_t size = impl_->records.size();
  if (size > 0 && size + std::int64_t(n) > impl_->max_bytes) {
    impl_->Rotate();
    if (impl_->fd < 0) return;
  }
  // A full disk: the line is dropped (the console has it), said once; the file is tried again a
  // second later, and when a line goes in again, the file says how many it lacks.
  const std::string& name = impl_->file.native();
  auto appended = impl_->records.Append(bytes, SteadyNowNs(), name);
  if (!appended) {
    ::close(impl_->fd);
    impl_->fd = -1;
    impl_->Lose(appended.error().what);
    return;
  }
  if (*appended == Appended::kFull)
    WriteAll(STDERR_FILENO,
             fmt::format("kobito: disk full: {}: log lines from {} are not written to it (the "
                         "console has them); retrying\n",
                         name, std::string_view(line.data(), 23)));
  if (*appended == Appended::kFull || *appended == Appended::kDropped) ++impl_->lost;
  if (*appended == Appended::kResumed) {
    const std::string notice = fmt::format(
        "{} warn  disk space again: {}: {} log lines were not written to it while the disk was "
        "full\n",
        std::string_view(line.data(), 23), name, impl_->records.dropped());
    if (impl_->console) WriteAll(STDERR_FILENO, notice);
    (void)impl_->records.Append(notice, SteadyNowNs(), name);
  }
}

std::int64_t Logger::lost_lines() const {
  if (!impl_) return 0;
  std::lock_guard lock(impl_->mutex);
  return impl_->lost;
}

}  // namespace kobito::runtime
