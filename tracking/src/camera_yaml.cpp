// Camera models in OpenCV FileStorage YAML, as `kobito calibrate camera` and OpenCV's own
// calibration tools write them.
#include "camera_yaml.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>

#include "kobito/config/reader.hpp"
#include "kobito/config/regular_file.hpp"

namespace kobito::tracking {
namespace {

// The longest side of a camera file's matrices: 14 distortion coefficients (OpenCV's longest).
constexpr int kMaxMatSide = 14;
// OpenCV reads a file a line at a time into a buffer of a few times its CV_FS_MAX_LEN (4096) and
// takes a column for an indentation: a longer line would be split into lines it never had.
constexpr std::size_t kMaxLineBytes = 4096;

// OpenCV 4.6's YAML reader loops for ever on some streams of more than one document: after the
// first document's top-level collection it steps three characters, expecting `---` or `...`, and
// spins where it finds a lone `-` (a hang the fuzzer found: "%YAML:1.0\n---x: 1\na---\n"). It
// cannot get there when the file is one document whose top-level mapping starts at the beginning
// of a line (a block, not a {flow}; a block sequence is read, then refused as not a map) and only
// blank lines and comments follow a `...`, as in every camera file OpenCV writes: anything else is
// refused here, with its line.
std::optional<std::string> YamlShapeProblem(std::string_view text) {
  enum class Part { kDirectives, kStarted, kDocument, kEnded } part = Part::kDirectives;
  int line_no = 0;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view line = text.substr(at, end - at);
    at = end + 1;
    ++line_no;
    const std::size_t first = line.find_first_not_of(" \t\r\xEF\xBB\xBF");
    if (first == std::string_view::npos || line[first] == '#') continue;  // blank or a comment
    const auto problem = [&](std::string_view what) {
      return fmt::format("line {}: {}", line_no, what);
    };
    const auto marker_alone = [&] {  // the three-character marker that starts the line
      const std::string_view rest = line.substr(3);
      const std::size_t c = rest.find_first_not_of(" \t\r");
      return c == std::string_view::npos || (rest[c] == '#' && c > 0);
    };
    if (part == Part::kEnded)
      return problem("text after the end of the document ('...'): a camera file is one document");
    if (line.starts_with("...")) {
      if (!marker_alone()) return problem("text after '...' (the end of the document)");
      part = Part::kEnded;
    } else if (line.starts_with("---")) {
      if (part == Part::kDocument)
        return problem("a second document ('---'): a camera file is one document");
      if (!marker_alone())
        return problem("text after '---' on its line: the camera's fields go on the lines below");
      part = Part::kStarted;
    } else if (part == Part::kDirectives && line[first] == '%') {
      continue;  // %YAML:1.0
    } else if (part != Part::kDocument) {
      const char c = line[first];
      if (first != 0 || !(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
        return problem(
            "expected the first field's name at the beginning of the line (image_width: …)");
      part = Part::kDocument;
    }
  }
  return std::nullopt;
}

}  // namespace

Result<CameraModel> LoadCameraModelYaml(const std::filesystem::path& file) {
  const std::string where = file.string();
  auto text = ReadRegularFile(file, kMaxTomlBytes);
  if (!text) return std::unexpected(text.error());
  // A camera file is text: OpenCV's XML reader runs off its buffer at a NUL byte (a crash the
  // fuzzer found), so none reaches it.
  if (const auto nul = text->find('\0'); nul != std::string::npos)
    return Fail(
        where,
        fmt::format("a NUL byte at byte {}: a camera file is text (YAML, XML or JSON)", nul));
  for (std::size_t at = 0, line_no = 1; at < text->size(); ++line_no) {
    const std::size_t end = std::min(text->find('\n', at), text->size());
    if (end - at > kMaxLineBytes)
      return Fail(where,
                  fmt::format("line {} is {} bytes long; a camera file's lines are at most {}",
                              line_no, end - at, kMaxLineBytes));
    at = end + 1;
  }
  // OpenCV picks its reader by how the text starts, after a UTF-8 byte-order mark.
  std::string_view body = *text;
  if (body.starts_with("\xEF\xBB\xBF")) body.remove_prefix(3);
  if (body.starts_with("%YAML")) {
    if (auto problem = YamlShapeProblem(*text)) return Fail(where, *problem);
  } else if (body.starts_with("<?xml")) {
    // OpenCV 4.6's XML reader dereferences null where the text ends inside a tag (`<s a=` at
    // the end: found by the fuzzer); a whole file ends with its root's closing tag.
    const std::size_t last = body.find_last_not_of(" \t\r\n");
    if (!body.substr(0, last + 1).ends_with("</opencv_storage>"))
      return Fail(where,
                  "an XML camera file ends with </opencv_storage>; this one does not (cut short?)");
  }
  cv::FileStorage fs;
  try {
    // From the text read above, so what was checked is what OpenCV reads.
    if (!fs.open(*text,
                 cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_AUTO))
      return Fail(where, "cannot open the camera file");
  } catch (const cv::Exception& e) {
    return Fail(where, fmt::format("not an OpenCV FileStorage file: {}", e.err));
  } catch (const std::exception& e) {  // OpenCV's parser lets some of its own through
    return Fail(where, fmt::format("not an OpenCV FileStorage file (OpenCV's reader failed: {})",
                                   e.what()));
  }
  if (!fs.root().isMap())
    return Fail(where,
                "not a camera file: expected a map of image_width, image_height, camera_matrix "
                "and distortion_coefficients at the top level");
  auto field = [&](const char* name) { return where + ": " + name; };
  auto read_mat = [&](const char* name, cv::Mat& out) -> Result<void> {
    const cv::FileNode node = fs[name];
    if (node.empty()) return Fail(field(name), "missing");
    // Checked before OpenCV reads it: OpenCV takes a rows or cols that is not a number for
    // 2^31 - 1 and allocates rows x cols elements before it looks at the data.
    const cv::FileNode rows = node.isMap() ? node["rows"] : cv::FileNode();
    const cv::FileNode cols = node.isMap() ? node["cols"] : cv::FileNode();
    if (!rows.isInt() || !cols.isInt() || int(rows) < 1 || int(rows) > kMaxMatSide ||
        int(cols) < 1 || int(cols) > kMaxMatSide)
      return Fail(field(name), fmt::format("expected an !!opencv-matrix whose rows and cols are "
                                           "whole numbers from 1 to {}",
                                           kMaxMatSide));
    try {
      node >> out;
    } catch (const cv::Exception& e) {
      return Fail(field(name), fmt::format("not a matrix: {}", e.err));
    }
    if (out.empty()) return Fail(field(name), "not a matrix (expected !!opencv-matrix)");
    out.convertTo(out, CV_64F);
    return {};
  };
  auto read_int = [&](const char* name, int& out) -> Result<void> {
    const cv::FileNode node = fs[name];
    if (!node.isInt()) return Fail(field(name), node.empty() ? "missing" : "expected an integer");
    out = int(node);
    if (out < 16 || out > 16384)
      return Fail(field(name), fmt::format("{} is outside 16..16384", out));
    return {};
  };

  CameraModel c;
  cv::Mat K, D;
  if (auto r = read_int("image_width", c.width_px); !r) return std::unexpected(r.error());
  if (auto r = read_int("image_height", c.height_px); !r) return std::unexpected(r.error());
  if (auto r = read_mat("camera_matrix", K); !r) return std::unexpected(r.error());
  if (auto r = read_mat("distortion_coefficients", D); !r) return std::unexpected(r.error());
  if (K.rows != 3 || K.cols != 3)
    return Fail(field("camera_matrix"), fmt::format("expected 3x3, found {}x{}", K.rows, K.cols));
  if (K.at<double>(0, 1) != 0 || K.at<double>(1, 0) != 0 || K.at<double>(2, 0) != 0 ||
      K.at<double>(2, 1) != 0 || K.at<double>(2, 2) != 1)
    return Fail(field("camera_matrix"),
                "expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew: this runtime's model has none)");
  c.fx_px = K.at<double>(0, 0);
  c.fy_px = K.at<double>(1, 1);
  c.cx_px = K.at<double>(0, 2);
  c.cy_px = K.at<double>(1, 2);
  // As camera.toml's fields (kMaxFocalPx, kMaxDistortion); NaN fails every comparison.
  const std::pair<const char*, double> focal[] = {{"fx", c.fx_px}, {"fy", c.fy_px}};
  for (const auto& [name, v] : focal)
    if (!(v > 0 && v <= kMaxFocalPx))
      return Fail(field("camera_matrix"),
                  fmt::format("focal length {} = {} is outside (0, {}]", name, v, kMaxFocalPx));
  const std::tuple<const char*, double, int> centre[] = {{"cx", c.cx_px, c.width_px},
                                                         {"cy", c.cy_px, c.height_px}};
  for (const auto& [name, v, size] : centre)
    if (!(v >= 0 && v <= size))
      return Fail(
          field("camera_matrix"),
          fmt::format("principal point {} = {} is outside the image (0..{})", name, v, size));
  // OpenCV's rational and thin-prism terms (entries 6..14) are not in the model; zeros are fine.
  const int n = int(D.total());
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    return Fail(field("distortion_coefficients"),
                fmt::format("expected 4, 5, 8, 12 or 14 numbers, found {}", n));
  const cv::Mat d = D.reshape(1, 1);
  for (int i = 5; i < n; ++i)
    if (d.at<double>(i) != 0)
      return Fail(field("distortion_coefficients"),
                  fmt::format("coefficient {} is {} but this runtime's model has only k1, k2, "
                              "p1, p2, k3 (calibrate without the rational or thin-prism model)",
                              i + 1, d.at<double>(i)));
  for (int i = 0; i < std::min(n, 5); ++i) {
    const double v = d.at<double>(i);
    if (!(std::abs(v) <= kMaxDistortion))
      return Fail(field("distortion_coefficients"),
                  fmt::format("coefficient {} is {}, outside -{}..{}", i + 1, v, kMaxDistortion,
                              kMaxDistortion));
    c.distortion[size_t(i)] = v;
  }
  return c;
}

}  // namespace kobito::tracking
