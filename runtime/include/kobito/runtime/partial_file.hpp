// Output files that are never seen half-written: a PartialFile writes TARGET.partial beside the
// target and Commit() renames it over the target, so a failed or interrupted run leaves the
// user's old file as it was (shared/DESIGN.md, "Errors"); the commit is durable (fsync of the file
// before the rename and of its folder after), so a power cut leaves the old file or the new one
// whole, never an empty one. Its bytes go to the disk through the record files' seam
// (kobito/config/record_file.hpp): the stream's when its buffer fills, a record's by Append, which
// a running installation's state log survives a full disk with. Errors name the path.
#pragma once

#include <filesystem>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "kobito/config/error.hpp"
#include "kobito/config/record_file.hpp"

namespace kobito::runtime {

class PartialFile {
 public:
  // Opens TARGET.partial for writing; `what` names the content in errors ("the state log").
  static Result<PartialFile> Create(const std::filesystem::path& target, std::string_view what);
  // An uncommitted file's .partial is removed.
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
  // Flushes, closes and renames the .partial over the target, durably (durable_file.hpp).
  Result<void> Commit();

 private:
  struct Impl;
  PartialFile(std::filesystem::path target, std::string what);
  std::filesystem::path target_, partial_;
  std::string what_;
  std::unique_ptr<Impl> impl_;  // null once committed (or moved from)
  RecordFile committed_;        // the records' figures, once committed
};

// One file a command will write: the option that names it ("--out") and its path (empty: the
// option was not given).
struct OutputFile {
  std::string_view option;
  std::filesystem::path path;
};

// Checks before any work that every output can be written where the user asked: its folder
// exists, it is not itself a folder, no two options name the same file (the later would replace
// the earlier), and it does not exist yet unless `force` (README "Commands": an existing output is
// refused without --force; with it, it is replaced through a PartialFile, a tag track by its
// writer at its first frame, tag_track.hpp). Errors name the option and the path.
Result<void> CheckOutputFiles(std::span<const OutputFile> outputs, bool force);
// The same for the files `names` a command writes into `folder` (the folder `option` names,
// created if missing): each one that exists is refused unless `force`.
Result<void> CheckOutputFolder(std::string_view option, const std::filesystem::path& folder,
                               std::span<const std::string> names, bool force);

// Writes `text` to `target` through a PartialFile.
Result<void> WriteFileAtomically(const std::filesystem::path& target, std::string_view text,
                                 std::string_view what);

}  // namespace kobito::runtime
