#include "kobito/config/record_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace kobito {
namespace {

std::atomic<DiskSeam*> installed{nullptr};

}  // namespace

ScopedDiskSeam::ScopedDiskSeam(DiskSeam& seam) { installed.store(&seam); }
ScopedDiskSeam::~ScopedDiskSeam() { installed.store(nullptr); }

ssize_t DiskWrite(int fd, std::span<const std::byte> bytes, off_t at) {
  if (DiskSeam* seam = installed.load()) return seam->Write(fd, bytes, at);
  return ::pwrite(fd, bytes.data(), bytes.size(), at);
}

bool IsDiskFull(int error) { return error == ENOSPC || error == EDQUOT; }

int RecordFile::Put(std::span<const std::byte> bytes) {
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = DiskWrite(fd_, bytes.subspan(done), off_t(size_ + std::int64_t(done)));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;  // nothing written and no reason: no room
      // Never half a record: what went in is cut off again (the file ends at the last record).
      if (done > 0 && ::ftruncate(fd_, off_t(size_)) != 0) return errno;
      return error;
    }
    done += size_t(n);
  }
  size_ += std::int64_t(bytes.size());
  return 0;
}

Result<void> RecordFile::Write(std::span<const std::byte> bytes, std::string_view name) {
  if (const int error = Put(bytes); error != 0)
    return Fail(std::string(name), std::strerror(error));
  return {};
}

Result<Appended> RecordFile::Append(std::span<const std::byte> bytes, StampNs now_ns,
                                    std::string_view name) {
  if (full_ && now_ns < retry_ns_) {
    ++dropped_;
    ++dropped_total_;
    return Appended::kDropped;
  }
  const int error = Put(bytes);
  if (error == 0) {
    if (!full_) return Appended::kWritten;
    full_ = false;
    return Appended::kResumed;
  }
  if (!IsDiskFull(error)) return Fail(std::string(name), std::strerror(error));
  const bool first = !full_;
  if (first) dropped_ = 0;
  full_ = true;
  retry_ns_ = now_ns + StampNs(std::llround(kDiskFullRetryS * 1e9));
  ++dropped_;
  ++dropped_total_;
  return first ? Appended::kFull : Appended::kDropped;
}

}  // namespace kobito
