// Output that reaches the disk a record at a time at the end of a file: a tag track's frame, the
// state log's lines of a frame, a log line. Every such write goes through one seam, DiskWrite
// (pwrite(2), or a stand-in: `kobito demo --faults disk-full:...`, docs/faults.md), and a record
// is on the disk whole or not at all: a write cut short is cut back to the last record's end.
// A running installation survives a full disk (ENOSPC, EDQUOT) with Append: the record is dropped,
// later ones are dropped without trying until kDiskFullRetryS has passed, and then tried again,
// so the file stays valid to its last record and goes on after a gap when space returns
// (docs/installation.md, "A full disk"). Write is the batch commands' kind: a full disk is an
// error.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "kobito/config/error.hpp"
#include "kobito/config/types.hpp"

namespace kobito {

// The disk as record files write to it.
class DiskSeam {
 public:
  virtual ~DiskSeam() = default;
  // pwrite(2): the bytes written (maybe fewer), or -1 with errno set.
  virtual ssize_t Write(int fd, std::span<const std::byte> bytes, off_t at) = 0;
};
// Installs `seam` for every record file of the process while it lives (one at a time).
class ScopedDiskSeam {
 public:
  explicit ScopedDiskSeam(DiskSeam& seam);
  ~ScopedDiskSeam();
  ScopedDiskSeam(const ScopedDiskSeam&) = delete;
  ScopedDiskSeam& operator=(const ScopedDiskSeam&) = delete;
};
// The installed seam's Write, or pwrite(2).
ssize_t DiskWrite(int fd, std::span<const std::byte> bytes, off_t at);
// A full disk, as errno says it.
bool IsDiskFull(int error);

// After a full disk, how long (the caller's clock: stream time, or the steady clock) until a
// record is tried again.
inline constexpr double kDiskFullRetryS = 1.0;

// What Append did with a record.
enum class Appended {
  kWritten,  // on the disk
  kFull,     // dropped: the disk is full (the first record of an outage)
  kDropped,  // dropped: still full, or not tried again yet
  kResumed,  // on the disk again after an outage (dropped() says how many were lost)
};

// The end of an open file `fd` (not owned) that is `size` bytes long.
class RecordFile {
 public:
  RecordFile() = default;
  RecordFile(int fd, std::int64_t size) : fd_(fd), size_(size) {}

  // `bytes` whole at the end, or an error: `name`, and errno's reason (a full disk too).
  Result<void> Write(std::span<const std::byte> bytes, std::string_view name);
  Result<void> Write(std::string_view text, std::string_view name) {
    return Write(std::as_bytes(std::span(text)), name);
  }
  // `bytes` whole at the end, or, on a full disk, dropped (see above); `now_ns` on the clock the
  // retries keep. Errors other than a full disk fail, naming `name`.
  Result<Appended> Append(std::span<const std::byte> bytes, StampNs now_ns, std::string_view name);
  Result<Appended> Append(std::string_view text, StampNs now_ns, std::string_view name) {
    return Append(std::as_bytes(std::span(text)), now_ns, name);
  }

  std::int64_t size() const { return size_; }
  bool full() const { return full_; }
  // Records dropped in the current outage (or the last one, after kResumed), and in all.
  std::int64_t dropped() const { return dropped_; }
  std::int64_t dropped_total() const { return dropped_total_; }

 private:
  int Put(std::span<const std::byte> bytes);  // 0, or errno (what was written cut back)
  int fd_ = -1;
  std::int64_t size_ = 0;
  bool full_ = false;
  StampNs retry_ns_ = 0;
  std::int64_t dropped_ = 0, dropped_total_ = 0;
};

}  // namespace kobito
