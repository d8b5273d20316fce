// Synthetic board views (synthetic_board.hpp). Each pixel's ray through the lens is intersected
// with the board plane and the board's pattern is evaluated there exactly; pixels whose
// neighbours differ are averaged over 4 x 4 sub-pixel rays, interpolated between the rays of
// pixel centres (the undistortion is smooth at that scale). No texture is resampled, so corners
// are where the geometry puts them up to the edge anti-aliasing, and the only errors a
// calibration sees are those of blur, noise and the detector.
#include "kobito/calibration/synthetic_board.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <glm/trigonometric.hpp>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "kobito/tracking/cv_util.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/tag_pattern.hpp"

namespace kobito::calibration {
namespace {

constexpr double kPaperMargin_m = 0.015;  // white paper around the pattern
constexpr int kSuper = 4;                 // sub-pixel rays per axis on edges

enum Material : std::uint8_t { kInk, kPaper, kBackground };

// The printed pattern's extent in the board frame: min and max corner.
std::pair<glm::dvec2, glm::dvec2> PatternBounds(const BoardDef& def, BoardKind kind) {
  if (kind == BoardKind::kAprilGrid) {
    const AprilGridDef& g = def.aprilgrid;
    return {{0, 0},
            {g.cols * g.tag_size_m + (g.cols - 1) * g.spacing_m,
             g.rows * g.tag_size_m + (g.rows - 1) * g.spacing_m}};
  }
  const ChessboardDef& c = def.chessboard;
  return {{-c.square_m, -c.square_m}, {c.inner_cols * c.square_m, c.inner_rows * c.square_m}};
}

}  // namespace

struct BoardRenderer::Impl {
  BoardDef def;
  BoardKind kind;
  CameraModel camera;
  BoardLook look;
  glm::dvec2 paper_min, paper_max;
  std::vector<tracking::TagPattern> patterns;  // AprilGrid: per tag, row by row
  int border_cells = 0;
  // Undistorted normalised rays (x/z, y/z) of pixel centres, over a one-pixel border:
  // ray(x, y) at rays[(y + 1) * (width + 2) + x + 1].
  std::vector<glm::dvec2> rays;

  // The ray through sub-pixel (x, y), interpolated between pixel centres. Plain scalars: this
  // and At() run for every pixel of every view, in debug builds too.
  void Ray(double x, double y, double& rx, double& ry) const {
    const int stride = camera.width_px + 2;
    const double fx = std::clamp(x + 1, 0.0, camera.width_px + 0.999);
    const double fy = std::clamp(y + 1, 0.0, camera.height_px + 0.999);
    const int ix = std::min(int(fx), camera.width_px), iy = std::min(int(fy), camera.height_px);
    const double ax = fx - ix, ay = fy - iy;
    const glm::dvec2* r = &rays[size_t(iy) * stride + ix];
    const double w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
    rx = w00 * r[0].x + w10 * r[1].x + w01 * r[stride].x + w11 * r[stride + 1].x;
    ry = w00 * r[0].y + w10 * r[1].y + w01 * r[stride].y + w11 * r[stride + 1].y;
  }

  Material At(double bx, double by) const {
    if (bx < paper_min.x || by < paper_min.y || bx > paper_max.x || by > paper_max.y)
      return kBackground;
    if (kind == BoardKind::kChessboard) {
      const double sq = def.chessboard.square_m;
      const int i = int(std::floor(bx / sq)) + 1, j = int(std::floor(by / sq)) + 1;
      if (i < 0 || j < 0 || i > def.chessboard.inner_cols || j > def.chessboard.inner_rows)
        return kPaper;
      return (i + j) % 2 == 0 ? kInk : kPaper;
    }
    const AprilGridDef& g = def.aprilgrid;
    const double pitch = g.tag_size_m + g.spacing_m;
    const int col = int(std::floor(bx / pitch)), row = int(std::floor(by / pitch));
    if (col < 0 || row < 0 || col >= g.cols || row >= g.rows) return kPaper;
    const double lx = bx - col * pitch, ly = by - row * pitch;
    if (lx >= g.tag_size_m || ly >= g.tag_size_m) return kPaper;  // the gap: white borders
    const tracking::TagPattern& p = patterns[size_t(row * g.cols + col)];
    const double cell = g.tag_size_m / p.black_cells;
    const int cx = std::min(int(lx / cell), p.black_cells - 1) + border_cells;
    const int cy = std::min(int(ly / cell), p.black_cells - 1) + border_cells;
    return p.is_white(cx, cy) ? kPaper : kInk;
  }
};

BoardRenderer::BoardRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BoardRenderer::~BoardRenderer() = default;
BoardRenderer::BoardRenderer(BoardRenderer&&) noexcept = default;
BoardRenderer& BoardRenderer::operator=(BoardRenderer&&) noexcept = default;

Result<BoardRenderer> BoardRenderer::Create(const BoardDef& def, BoardKind kind,
                                            const CameraModel& camera, const BoardLook& look) {
  auto impl = std::make_unique<Impl>();
  impl->def = def;
  impl->kind = kind;
  impl->camera = camera;
  impl->look = look;
  const auto [lo, hi] = PatternBounds(def, kind);
  impl->paper_min = lo - kPaperMargin_m;
  impl->paper_max = hi + kPaperMargin_m;
  if (kind == BoardKind::kAprilGrid) {
    const AprilGridDef& g = def.aprilgrid;
    for (int i = 0; i < g.TagCount(); ++i) {
      auto p = tracking::MakeTagPattern(g.family, g.first_id + i);
      if (!p) return std::unexpected(p.error());
      impl->border_cells = (p->total_cells - p->black_cells) / 2;
      impl->patterns.push_back(std::move(*p));
    }
  }
  std::vector<cv::Point2d> pixels, ideal;
  for (int y = -1; y <= camera.height_px; ++y)
    for (int x = -1; x <= camera.width_px; ++x) pixels.emplace_back(x, y);
  try {
    cv::undistortPoints(
        pixels, ideal, tracking::CameraMatrix(camera), tracking::DistortionVector(camera),
        cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  } catch (const cv::Exception& e) {
    return Fail("synthetic board", fmt::format("cannot invert the lens distortion: {}", e.err));
  }
  impl->rays.reserve(ideal.size());
  for (const cv::Point2d& p : ideal) impl->rays.emplace_back(p.x, p.y);
  return BoardRenderer(std::move(impl));
}

tracking::GrayImage BoardRenderer::Render(const Pose& T_camera_board, std::uint64_t seed) const {
  const Impl& s = *impl_;
  const int w = s.camera.width_px, h = s.camera.height_px;
  // Board plane point (u, v) -> camera ray: lambda * (x, y, 1) = [r1 r2 t] (u, v, 1).
  const glm::dmat3 R = glm::mat3_cast(T_camera_board.q);
  const glm::dmat3 to_board = glm::inverse(glm::dmat3(R[0], R[1], T_camera_board.p));
  double m[9];  // row-major
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[3 * r + c] = to_board[c][r];
  auto material = [&](double rx, double ry) {
    const double bz = m[6] * rx + m[7] * ry + m[8];
    if (bz <= 0) return kBackground;  // the plane is behind the camera along this ray
    return s.At((m[0] * rx + m[1] * ry + m[2]) / bz, (m[3] * rx + m[4] * ry + m[5]) / bz);
  };
  const float grey[] = {float(s.look.ink_grey), float(s.look.paper_grey),
                        float(s.look.background_grey)};

  cv::Mat_<std::uint8_t> kind(h, w);
  for (int y = 0; y < h; ++y) {
    const glm::dvec2* ray = &s.rays[size_t(y + 1) * (w + 2) + 1];
    std::uint8_t* row = kind[y];
    for (int x = 0; x < w; ++x) row[x] = material(ray[x].x, ray[x].y);
  }
  // A pixel is on an edge when its 3 x 3 neighbourhood holds two materials.
  cv::Mat_<std::uint8_t> hi, lo;
  cv::dilate(kind, hi, cv::Mat());
  cv::erode(kind, lo, cv::Mat());
  cv::Mat_<float> image(h, w);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (hi(y, x) == lo(y, x)) {
        image(y, x) = grey[kind(y, x)];
        continue;
      }
      float sum = 0;
      for (int j = 0; j < kSuper; ++j)
        for (int i = 0; i < kSuper; ++i) {
          double rx, ry;
          s.Ray(x + (i + 0.5) / kSuper - 0.5, y + (j + 0.5) / kSuper - 0.5, rx, ry);
          sum += grey[material(rx, ry)];
        }
      image(y, x) = sum / (kSuper * kSuper);
    }

  cv::RNG rng(seed * 2654435761u + 977u);
  return tracking::SensorImage(image, s.look.blur_sigma_px, s.look.exposure_jitter,
                               s.look.noise_sigma, rng);
}

std::vector<Pose> ScriptedBoardPoses(const CameraModel& camera, const BoardDef& def, BoardKind kind,
                                     int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const auto [lo, hi] = PatternBounds(def, kind);
  const glm::dvec2 centre_b = (lo + hi) / 2.0;
  const double width_m = hi.x - lo.x;
  const std::array<glm::dvec3, 4> outline{glm::dvec3(lo.x, lo.y, 0), glm::dvec3(hi.x, lo.y, 0),
                                          glm::dvec3(hi.x, hi.y, 0), glm::dvec3(lo.x, hi.y, 0)};
  // Targets over a 3 x 3 grid of the image, apparent widths near to far, and tilts frontal,
  // left, right, up, down, in cycles of co-prime lengths so the combinations vary.
  constexpr double kWidths[] = {0.85, 0.62, 0.45, 0.7};
  constexpr double kTilts[][2] = {{0, 0}, {0, 1}, {0, -1}, {1, 0}, {-1, 0}};
  std::vector<Pose> poses;
  for (int i = 0; i < count; ++i) {
    const int cell = (i * 4) % 9;  // visits all nine cells, not in reading order
    glm::dvec2 target{(cell % 3 + 0.5) / 3.0, (cell / 3 + 0.5) / 3.0};
    target += glm::dvec2(uniform(-0.08, 0.08), uniform(-0.08, 0.08));
    double apparent = kWidths[i % 4] * uniform(0.92, 1.08);
    // Tilted about an axis in the image plane: frontal views a little, about any axis.
    const auto& tilt = kTilts[i % 5];
    const bool frontal = tilt[0] == 0 && tilt[1] == 0;
    const double axis_angle = uniform(0, 2 * std::numbers::pi);
    const glm::dvec3 axis = frontal ? glm::dvec3(std::cos(axis_angle), std::sin(axis_angle), 0)
                                    : glm::dvec3(tilt[0], tilt[1], 0);
    const glm::dquat q =
        glm::angleAxis(glm::radians(frontal ? uniform(0, 8) : uniform(30, 45)), axis) *
        glm::angleAxis(glm::radians(uniform(-20, 20)), glm::dvec3(0, 0, 1));
    Pose T;
    for (int attempt = 0; attempt < 30; ++attempt) {
      const double z = camera.fx_px * width_m / (apparent * camera.width_px);
      const glm::dvec2 px = target * glm::dvec2(camera.width_px, camera.height_px);
      const glm::dvec3 centre_c{(px.x - camera.cx_px) / camera.fx_px * z,
                                (px.y - camera.cy_px) / camera.fy_px * z, z};
      T = {centre_c - q * glm::dvec3(centre_b, 0), q};
      // The AprilGrid may be cut by the image border (its centre is in view); the chessboard
      // is moved inwards and away until it is wholly in view, 3% of the width from the border.
      if (kind == BoardKind::kAprilGrid) break;
      const double margin = 0.03 * camera.width_px;
      bool inside = true;
      for (const glm::dvec3& c : outline) {
        const glm::dvec2 p = tracking::Project(camera, T * c);
        inside &= p.x >= margin && p.y >= margin && p.x < camera.width_px - margin &&
                  p.y < camera.height_px - margin;
      }
      if (inside) break;
      target = glm::mix(target, glm::dvec2(0.5), 0.15);
      apparent *= 0.95;
    }
    poses.push_back(T);
  }
  return poses;
}

namespace {

class SyntheticBoardSource final : public tracking::FrameSource {
 public:
  SyntheticBoardSource(BoardRenderer renderer, std::vector<Pose> poses, int frames_per_view,
                       std::uint32_t seed, StampNs start_ns)
      : renderer_(std::move(renderer)),
        poses_(std::move(poses)),
        frames_per_view_(frames_per_view),
        seed_(seed),
        start_ns_(start_ns) {}

  Result<tracking::SourceStatus> Next(tracking::Frame& out) override {
    const size_t pose = size_t(index_ / frames_per_view_);
    if (pose >= poses_.size()) return tracking::SourceStatus::kEnd;
    out.image = renderer_.Render(poses_[pose], std::uint64_t(index_) * 7919u + seed_);
    out.index = index_;
    out.stamp_ns = start_ns_ + index_ * 1'000'000'000 / 30;
    ++index_;
    return tracking::SourceStatus::kFrame;
  }

 private:
  BoardRenderer renderer_;
  std::vector<Pose> poses_;
  int frames_per_view_;
  std::uint32_t seed_;
  StampNs start_ns_;
  std::int64_t index_ = 0;
};

}  // namespace

Result<std::unique_ptr<tracking::FrameSource>> OpenSyntheticBoardSource(
    const BoardDef& def, BoardKind kind, const CameraModel& camera, const BoardLook& look,
    std::uint32_t seed, int poses, int frames_per_view, StampNs start_ns) {
  auto renderer = BoardRenderer::Create(def, kind, camera, look);
  if (!renderer) return std::unexpected(renderer.error());
  return std::make_unique<SyntheticBoardSource>(std::move(*renderer),
                                                ScriptedBoardPoses(camera, def, kind, poses, seed),
                                                std::max(frames_per_view, 1), seed, start_ns);
}

}  // namespace kobito::calibration
