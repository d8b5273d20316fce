// The one way kobito writes a file: never seen half-written, and whole after a power cut. A
// PartialFile writes TARGET.partial beside the target and Commit() puts it in place durably: its
// bytes to the disk (fsync), one rename over the target, then the folder (which holds the name) to
// the disk. So a failed or interrupted run (an error, Ctrl-C, kill -9) leaves the user's old file
// as it was (shared/DESIGN.md, "Errors"), and after a power cut the target is the old file or the
// whole new one, never an empty one. Every output goes through it; the tag-track recorder, which
// records in place so that a killed recording replays (kobito/tracking/tag_track.hpp), uses the
// sync and the rename below. A PartialFile's bytes go to the disk through the record files' seam
// (record_file.hpp): the stream's when its buffer fills, a record's by Append, with which a
// running installation's state log survives a full disk. Errors name the path.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "kobito/config/error.hpp"
#include "kobito/config/record_file.hpp"

namespace kobito {

class PartialFile {
 public:
  // Opens TARGET.partial for writing (emptied if a killed run left one); `what` names the content
  // in errors ("the state log").
  static Result<PartialFile> Create(const std::filesystem::path& target, std::string_view what);
  // An uncommitted file's .partial is removed: the target stays as it was.
  ~PartialFile();
  PartialFile(PartialFile&&) noexcept;
  PartialFile& operator=(PartialFile&&) = delete;

  // Buffered; a write that fails (a full disk too) fails the Commit, naming the reason.
  std::ostream& stream();
  // The stream's bytes to the file now; the first write that failed, naming the reason.
  Result<void> Flush();
  // The stream's bytes, then `record` whole, or on a full disk dropped (RecordFile::Append;
  // `now_ns` is the retries' clock).
  Result<Appended> Append(std::string_view record, StampNs now_ns);
  const RecordFile& records() const;  // also once committed
  const std::filesystem::path& target() const { return target_; }
  // Flushes, writes the .partial to the disk, closes it and renames it over the target, then
  // writes the folder to the disk. On an error the .partial is removed and the target left.
  Result<void> Commit();

 private:
  struct Impl;
  PartialFile(std::filesystem::path target, std::string what);
  std::filesystem::path target_, partial_;
  std::string what_;
  std::unique_ptr<Impl> impl_;  // null once committed (or moved from)
  RecordFile committed_;        // the records' figures, once committed
};

// Writes `bytes` to `target` through a PartialFile; `what` names them in errors ("the layout
// file").
Result<void> WriteFileAtomically(const std::filesystem::path& target, std::string_view bytes,
                                 std::string_view what);
// The same for binary bytes (an encoded PNG).
inline Result<void> WriteFileAtomically(const std::filesystem::path& target,
                                        std::span<const std::uint8_t> bytes,
                                        std::string_view what) {
  return WriteFileAtomically(
      target, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), what);
}

// Writes the bytes and the size of the open file `fd` (named `path` in errors) to the disk.
Result<void> SyncFile(int fd, const std::filesystem::path& path);
// Writes the folder that holds `file` (the names in it: a new or renamed file) to the disk.
Result<void> SyncFolderOf(const std::filesystem::path& file);
// Renames `from` (a file already on the disk: SyncFile) over `to` in one step, then writes the
// folder to the disk: after a power cut `to` is the old file or `from`'s.
Result<void> RenameDurably(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace kobito
