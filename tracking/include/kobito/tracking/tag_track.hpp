// Tag tracks: per camera frame, its stamp, image size and every accepted detection, after a header
// with the camera model and tag layouts used. Replaying a track through the Tracker instead of
// camera + detector reproduces the live poses bit for bit. Format: docs/tag-track-format.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/config/record_file.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

struct TagTrackHeader {
  std::string family;  // of every detection in the track
  CameraModel camera;
  std::vector<TagLayout> layouts;  // the table's and the can's, as used live
};

struct TagTrackFrame {
  std::int64_t frame = 0;
  StampNs stamp_ns = 0;
  int width_px = 0, height_px = 0;
  bool full_frame = true;  // detections from a full-frame pass (else from regions)
  std::vector<TagDetection> detections;
};

struct TagTrack {
  TagTrackHeader header;
  std::vector<TagTrackFrame> frames;
  std::optional<std::string> warning;  // set when the file ends in a cut-off record
};

// The header recording `def` (its family, camera and the table and can layouts).
TagTrackHeader HeaderFor(const TrackingConfig& def);
// `def` with the camera and layouts of a recorded track, so a replay solves with exactly what the
// live run used. Fails when the track has no "table" or "can" layout or another family.
Result<TrackingConfig> WithRecordedModels(const TrackingConfig& def, const TagTrackHeader& header);

// Appends frames to a new track file (docs/tag-track-format.md, "Crash tolerance"). Each record
// is written whole with one write (through the record files' seam, record_file.hpp), so a crash
// (kill -9) loses at most the record being written;
// the file is fsynced when it gets its name and then at least every kTagTrackSyncEveryS, so a
// power cut loses at most that much of the recording. Until its first frame the file has no name
// (O_TMPFILE where the filesystem has it): a track under its name always holds a header and a
// frame, and a recording stopped before its first frame leaves nothing. Without `replace` it
// never overwrites: a path that exists is refused by Create, and again when the file is named.
// With `replace` (kobito's --force) an existing file stays as it was until the first frame, when
// the new track takes its place in one rename (linked to a unique name in the same folder first;
// RenameDurably, kobito/config/durable_file.hpp).
inline constexpr double kTagTrackSyncEveryS = 1.0;
class TagTrackWriter {
 public:
  static Result<TagTrackWriter> Create(const std::filesystem::path& path,
                                       const TagTrackHeader& header, bool replace = false);
  ~TagTrackWriter();  // Close(), its error dropped
  TagTrackWriter(TagTrackWriter&&) noexcept;
  TagTrackWriter& operator=(TagTrackWriter&&) noexcept;

  // Writes the frame's record whole (a record cut short by the disk is cut back); a full disk is
  // an error (the batch commands').
  Result<void> Append(const TagTrackFrame& frame);
  // The same in a running installation: on a full disk the record is dropped and the disk tried
  // again a second later by the frames' stamps (RecordFile::Append). The track then has a gap,
  // frames and stamps that jump, which a replay steps over like a camera outage.
  Result<Appended> AppendOrDrop(const TagTrackFrame& frame);
  const RecordFile& records() const { return file_; }
  // Writes what was appended to the disk and closes the file; without a frame, nothing is left.
  Result<void> Close();
  std::int64_t frames() const { return frames_; }  // appended (and written)
  const std::filesystem::path& path() const { return path_; }

 private:
  TagTrackWriter(int fd, std::filesystem::path path, std::filesystem::path temporary, bool named,
                 bool replace);
  Result<void> Name();  // the first frame's: the unnamed file gets its path
  Result<Appended> Put(const TagTrackFrame& frame, bool drop_on_full);
  int fd_ = -1;
  std::filesystem::path path_;
  std::filesystem::path temporary_;  // the file's name in path_'s folder while it replaces path_
  bool named_ = false;               // the file is under path_ (or temporary_, when not empty)
  bool replace_ = false;             // path_ may exist and is then replaced
  RecordFile file_;                  // fd_'s end
  std::int64_t frames_ = 0;
  std::int64_t synced_ns_ = 0;  // steady clock of the last fsync
  std::vector<std::uint8_t> buffer_;
};

// Strict reading: a bad magic, a checksum mismatch, a malformed or out-of-range record is an
// error naming the record number (0 is the header) and its byte offset; a cut-off last record is
// a warning and the frames before it are returned. ReadTagTrack reads only a regular file of at
// most kMaxTagTrackBytes (a day of a demo recording is about 1 GB).
inline constexpr std::uintmax_t kMaxTagTrackBytes = std::uintmax_t{1} << 30;
Result<TagTrack> ReadTagTrack(const std::filesystem::path& path);
Result<TagTrack> ParseTagTrack(std::span<const std::uint8_t> bytes, const std::string& name);

}  // namespace kobito::tracking
