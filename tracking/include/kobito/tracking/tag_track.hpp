// Tag tracks: per camera frame, its stamp, image size and every accepted detection, after a header
// with the camera model and tag layouts used. Replaying a track through the Tracker instead of
// camera + detector reproduces the live poses bit for bit. Format: docs/tag-track-format.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/tracking/detector.hpp"
#include "kobito/tracking/tracking_def.hpp"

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
TagTrackHeader HeaderFor(const TrackingDef& def);
// `def` with the camera and layouts of a recorded track, so a replay solves with exactly what the
// live run used. Fails when the track has no "table" or "can" layout or another family.
Result<TrackingDef> WithRecordedModels(const TrackingDef& def, const TagTrackHeader& header);

// Appends frames to a track; each record is written and flushed whole, so a crash loses at most
// the record being written. Create(path) makes a new file and never overwrites one (creating over
// an existing file fails); Create(out) writes into a stream the caller owns and keeps open, e.g. a
// file that replaces an older one when it is complete (kobito's PartialFile), `name` naming it in
// errors.
class TagTrackWriter {
 public:
  static Result<TagTrackWriter> Create(const std::filesystem::path& path,
                                       const TagTrackHeader& header);
  static Result<TagTrackWriter> Create(std::ostream& out, const std::filesystem::path& name,
                                       const TagTrackHeader& header);
  ~TagTrackWriter();
  TagTrackWriter(TagTrackWriter&&) noexcept;
  TagTrackWriter& operator=(TagTrackWriter&&) noexcept;

  Result<void> Append(const TagTrackFrame& frame);

 private:
  TagTrackWriter(std::unique_ptr<std::ofstream> owned, std::ostream* out,
                 std::filesystem::path path);
  Result<void> Start(const TagTrackHeader& header);
  std::unique_ptr<std::ofstream> owned_;  // Create(path)'s file
  std::ostream* out_ = nullptr;
  std::filesystem::path path_;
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
