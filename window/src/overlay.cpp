#include "overlay.hpp"

#include <backends/imgui_impl_opengl3.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <imgui.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "kobito/tracking/projection.hpp"

namespace kobito::window {
namespace {

bool Finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool Finite(const Pose& T) {
  return Finite(T.p) && std::isfinite(T.q.w) && Finite(glm::dvec3(T.q.x, T.q.y, T.q.z));
}
// Pixels beyond this are not drawn: far outside any image, and still exact as floats.
bool Drawable(glm::dvec2 px) {
  return std::isfinite(px.x) && std::isfinite(px.y) && std::abs(px.x) < 1e6 && std::abs(px.y) < 1e6;
}

ImU32 Colour(const glm::dvec3& srgb, double alpha = 1.0) {
  return ImGui::ColorConvertFloat4ToU32(
      ImVec4(static_cast<float>(srgb.x), static_cast<float>(srgb.y), static_cast<float>(srgb.z),
             static_cast<float>(alpha)));
}

// OpenCV pixel (centre of the top-left pixel at 0) to ImGui's (its corner at 0).
ImVec2 ToImGui(glm::dvec2 px) {
  return {static_cast<float>(px.x + 0.5), static_cast<float>(px.y + 0.5)};
}

// `text` (lines) centred on `anchor` horizontally and, with `above`, above it, else centred on it
// too; over a dark box so it reads on any background, and moved into the image if it would cross
// its edge.
void Label(ImDrawList& list, ImVec2 anchor, bool above, std::string_view text, ImU32 colour) {
  const char* end = text.data() + text.size();
  const ImVec2 size = ImGui::CalcTextSize(text.data(), end);
  const ImVec2 image = ImGui::GetIO().DisplaySize;
  const ImVec2 at(
      std::round(std::clamp(anchor.x - size.x / 2, 3.0f, std::max(3.0f, image.x - size.x - 3))),
      std::round(std::clamp(anchor.y - (above ? size.y : size.y / 2), 2.0f,
                            std::max(2.0f, image.y - size.y - 2))));
  list.AddRectFilled(ImVec2(at.x - 3, at.y - 2), ImVec2(at.x + size.x + 3, at.y + size.y + 2),
                     IM_COL32(0, 0, 0, 160), 3.0f);
  list.AddText(at, colour, text.data(), end);
}

// fmt into a fixed buffer: labels are formatted every frame without allocating.
template <size_t N, class... Args>
std::string_view Format(std::array<char, N>& buffer, fmt::format_string<Args...> f,
                        Args&&... args) {
  const auto r = fmt::format_to_n(buffer.data(), N, f, std::forward<Args>(args)...);
  return {buffer.data(), std::min(r.size, N)};
}

}  // namespace

std::vector<std::array<int, 2>> HullEdges(std::span<const glm::dvec3> points) {
  std::vector<std::array<int, 2>> edges;
  if (points.size() < 2) return edges;
  double extent = 0;
  for (const glm::dvec3& p : points) extent = std::max(extent, glm::distance(p, points[0]));
  const double eps = 1e-9 * std::max(extent, 1e-30);
  std::vector<double> angles;
  const int n = static_cast<int>(points.size());
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      glm::dvec3 d = points[size_t(j)] - points[size_t(i)];
      if (glm::length(d) <= eps) continue;
      d = glm::normalize(d);
      // Seen along the segment, the other points lie within less than half a turn around it
      // exactly when a plane through it has them all on one side.
      const glm::dvec3 u = glm::normalize(
          glm::cross(d, std::abs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
      const glm::dvec3 v = glm::cross(d, u);
      angles.clear();
      for (int k = 0; k < n; ++k) {
        if (k == i || k == j) continue;
        const glm::dvec3 w = points[size_t(k)] - points[size_t(i)];
        const double a = glm::dot(w, u), b = glm::dot(w, v);
        if (std::hypot(a, b) > eps) angles.push_back(std::atan2(b, a));
      }
      std::sort(angles.begin(), angles.end());
      double gap = angles.empty() ? 2 * std::numbers::pi
                                  : 2 * std::numbers::pi - (angles.back() - angles.front());
      for (size_t k = 1; k < angles.size(); ++k) gap = std::max(gap, angles[k] - angles[k - 1]);
      if (gap > std::numbers::pi + 1e-7) edges.push_back({i, j});
    }
  }
  return edges;
}

Result<std::unique_ptr<DebugOverlay>> DebugOverlay::Create(const WindowSettings& settings,
                                                           const CameraModel& camera,
                                                           const LensWarp& warp, double head_m) {
  std::unique_ptr<DebugOverlay> o(new DebugOverlay);
  o->settings_ = settings;
  o->camera_ = camera;
  o->field_lo_px_ = glm::dvec2(warp.origin_px);
  o->field_hi_px_ = glm::dvec2(warp.origin_px + warp.size_px);
  o->head_m_ = head_m;

  IMGUI_CHECKVERSION();
  ImGuiContext* previous = ImGui::GetCurrentContext();
  o->imgui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(o->imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the working directory
  io.LogFilename = nullptr;
  io.DisplaySize =
      ImVec2(static_cast<float>(camera.width_px), static_cast<float>(camera.height_px));
  ImGui::StyleColorsDark();
  o->backend_ = ImGui_ImplOpenGL3_Init("#version 330 core");
  ImGui::SetCurrentContext(previous);
  if (!o->backend_)
    return Fail("Kobito Window",
                "Dear ImGui's OpenGL 3 backend cannot load OpenGL (libGL.so.1) for the overlay");
  return o;
}

DebugOverlay::~DebugOverlay() {
  if (!imgui_) return;
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(imgui_);
  if (backend_) ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(imgui_);
  ImGui::SetCurrentContext(previous == imgui_ ? nullptr : previous);
}

void DebugOverlay::SetShapes(const CharacterDef& character) {
  shapes_.clear();
  for (const auto& [shape, colour] :
       {std::pair{&character.floor_contact, settings_.floor_shape_colour},
        std::pair{&character.can_contact, settings_.can_shape_colour}}) {
    shapes_.push_back({shape->points_m, HullEdges(shape->points_m), Colour(colour)});
  }
}

bool DebugOverlay::ScreenOf(const Pose& T_camera_x, const glm::dvec3& p_x, float& x,
                            float& y) const {
  const glm::dvec3 p = T_camera_x * p_x;
  if (!(p.z >= settings_.near_m) || !Finite(p)) return false;
  // Beyond the field the lens model was fitted to, its polynomial may fold back into the image.
  const glm::dvec2 ideal(camera_.fx_px * p.x / p.z + camera_.cx_px,
                         camera_.fy_px * p.y / p.z + camera_.cy_px);
  if (!(glm::all(glm::greaterThanEqual(ideal, field_lo_px_)) &&
        glm::all(glm::lessThanEqual(ideal, field_hi_px_))))
    return false;
  const ImVec2 s = ToImGui(tracking::Project(camera_, p));
  x = s.x, y = s.y;
  return true;
}

void DebugOverlay::Segment(ImDrawList& list, const Pose& T_camera_x, const glm::dvec3& a,
                           const glm::dvec3& b, ImU32 colour, int pieces) const {
  constexpr int kMaxPieces = 16;
  std::array<ImVec2, kMaxPieces + 1> run;
  pieces = std::clamp(pieces, 1, kMaxPieces);
  const auto thickness = static_cast<float>(settings_.line_px);
  int count = 0;
  for (int i = 0; i <= pieces; ++i) {
    float x = 0, y = 0;
    if (ScreenOf(T_camera_x, glm::mix(a, b, double(i) / pieces), x, y)) {
      run[size_t(count++)] = ImVec2(x, y);
      if (i < pieces) continue;
    }
    // A point off the drawable field ends the run.
    if (count >= 2) list.AddPolyline(run.data(), count, colour, ImDrawFlags_None, thickness);
    count = 0;
  }
}

void DebugOverlay::DrawLayers(ImDrawList& list, const SceneView& scene,
                              const OverlayToggles& toggles) const {
  const auto thickness = static_cast<float>(settings_.line_px);
  const ImU32 white = IM_COL32(255, 255, 255, 255);
  std::array<char, 192> text{};
  if (toggles.tags) {
    const ImU32 colour = Colour(settings_.tag_colour);
    for (const TagOutline& tag : scene.overlay.tags) {
      if (!std::all_of(tag.corners_px.begin(), tag.corners_px.end(), Drawable)) continue;
      std::array<ImVec2, 4> corners;
      glm::dvec2 centre(0.0);
      for (size_t i = 0; i < 4; ++i) {
        corners[i] = ToImGui(tag.corners_px[i]);
        centre += tag.corners_px[i] / 4.0;
      }
      list.AddPolyline(corners.data(), 4, colour, ImDrawFlags_Closed, thickness);
      Label(list, ToImGui(centre), false, Format(text, "{}", tag.id), colour);
    }
  }
  if (toggles.axes && Finite(scene.T_camera_table)) {
    auto axes = [&](const Pose& T_camera_x, double length_m) {
      const ImU32 colours[] = {IM_COL32(255, 40, 40, 255), IM_COL32(40, 230, 40, 255),
                               IM_COL32(50, 90, 255, 255)};
      for (int i = 0; i < 3; ++i) {
        glm::dvec3 tip(0.0);
        tip[i] = length_m;
        Segment(list, T_camera_x, glm::dvec3(0.0), tip, colours[i], 16);
      }
    };
    axes(scene.T_camera_table, settings_.table_axis_m);
    if (scene.can_present && Finite(scene.T_table_can))
      axes(scene.T_camera_table * scene.T_table_can, settings_.can_axis_m);
  }
  if (!Finite(scene.T_camera_table)) return;
  for (size_t i = 0; i < scene.kobitos.size(); ++i) {
    const Pose& T_table_body = scene.kobitos[i].T_table_body;
    if (!Finite(T_table_body)) continue;
    const Pose T_camera_body = scene.T_camera_table * T_table_body;
    if (toggles.shapes) {
      for (const Shape& shape : shapes_) {
        for (const auto& [a, b] : shape.edges)
          Segment(list, T_camera_body, shape.points_m[size_t(a)], shape.points_m[size_t(b)],
                  shape.colour, 4);
      }
    }
    float x = 0, y = 0;
    if (toggles.labels && i < scene.overlay.labels.size() &&
        ScreenOf(T_camera_body, glm::dvec3(0, head_m_, 0), x, y)) {
      const KobitoLabel& l = scene.overlay.labels[i];
      Label(list, ImVec2(x, y - 4), true,
            Format(text, "#{} {} / {}\n{} k [{:.2f}]", i, l.posture, l.action, l.set,
                   fmt::join(l.k, " ")),
            white);
    }
  }
}

void DebugOverlay::DrawPanels(const SceneView& scene, OverlayToggles& toggles) const {
  const ImGuiWindowFlags flags = ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoSavedSettings |
                                 ImGuiWindowFlags_NoFocusOnAppearing;
  if (toggles.panel) {
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
    if (ImGui::Begin("Kobito overlay (F1)", &toggles.panel, flags)) {
      ImGui::Checkbox("1  tag outlines", &toggles.tags);
      ImGui::SameLine();
      ImGui::TextDisabled("(%zu)", scene.overlay.tags.size());
      ImGui::Checkbox("2  object axes", &toggles.axes);
      ImGui::Checkbox("3  collision shapes", &toggles.shapes);
      if (shapes_.empty()) {
        ImGui::SameLine();
        ImGui::TextDisabled("(none given)");
      }
      ImGui::Checkbox("4  Kobito labels", &toggles.labels);
      ImGui::Checkbox("5  timing", &toggles.timing);
      ImGui::TextDisabled("0: all off   Esc: quit");
    }
    ImGui::End();
  }
  if (toggles.timing) {
    ImGui::SetNextWindowPos(ImVec2(static_cast<float>(camera_.width_px) - 10, 10), ImGuiCond_Always,
                            ImVec2(1, 0));
    if (ImGui::Begin("Timing", nullptr, flags | ImGuiWindowFlags_NoMove)) {
      if (scene.overlay.timing.empty()) ImGui::TextDisabled("no timing data");
      for (const StageTime& t : scene.overlay.timing)
        ImGui::Text("%-12.*s %8.2f ms", static_cast<int>(t.name.size()), t.name.data(), t.ms);
    }
    ImGui::End();
  }
}

void DebugOverlay::DrawGuide(ImDrawList& list, const GuideView& guide) const {
  const auto size = ImGui::GetIO().DisplaySize;
  std::array<char, 16> text{};
  for (const GuideRegion& r : guide.regions) {
    if (!Drawable(r.lo_px) || !Drawable(r.hi_px) || !std::isfinite(r.covered)) continue;
    const double covered = std::clamp(r.covered, 0.0, 1.0);
    const glm::dvec3 colour =
        glm::mix(settings_.guide_missing_colour, settings_.guide_covered_colour, covered);
    // The region holds the pixels whose centres lie in it; ImGui's pixel i spans i..i+1.
    const ImVec2 lo(std::ceil(float(r.lo_px.x)), std::ceil(float(r.lo_px.y)));
    const ImVec2 hi(std::ceil(float(r.hi_px.x)), std::ceil(float(r.hi_px.y)));
    list.AddRectFilled(lo, hi, Colour(colour, settings_.guide_shade));
    list.AddRect(ImVec2(lo.x + 0.5f, lo.y + 0.5f), ImVec2(hi.x - 0.5f, hi.y - 0.5f),
                 Colour(colour, 0.9));
    Label(list, ImVec2(lo.x + 24, lo.y + 12), false,
          Format(text, "{:.0f}%", std::floor(100 * covered)), Colour(colour));
  }
  const ImU32 point = Colour(settings_.tag_colour);
  for (const glm::dvec2& p : guide.points_px)
    if (Drawable(p)) list.AddCircleFilled(ToImGui(p), 2.5f, point);
  if (guide.flash) {
    const auto border = static_cast<float>(settings_.guide_flash_px);
    list.AddRect(ImVec2(border / 2, border / 2), ImVec2(size.x - border / 2, size.y - border / 2),
                 Colour(settings_.guide_covered_colour), 0, ImDrawFlags_None, border);
  }
  if (guide.lines.empty()) return;
  ImGui::SetNextWindowPos(ImVec2(12, size.y - 12), ImGuiCond_Always, ImVec2(0, 1));
  ImGui::SetNextWindowBgAlpha(0.8f);
  if (ImGui::Begin("Calibration guide", nullptr,
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                       ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoTitleBar |
                       ImGuiWindowFlags_NoInputs)) {
    // Long lines (what is missing) wrap at two thirds of the image.
    ImGui::PushTextWrapPos(size.x * 2 / 3);
    for (const std::string& line : guide.lines)
      ImGui::TextUnformatted(line.data(), line.data() + line.size());
    ImGui::PopTextWrapPos();
  }
  ImGui::End();
}

void DebugOverlay::Draw(const SceneView& scene, const OverlayInput& input, OverlayToggles& toggles,
                        GLuint output_fbo) {
  const glm::ivec2 size(camera_.width_px, camera_.height_px);
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(size.x), static_cast<float>(size.y));
  io.DisplayFramebufferScale = ImVec2(1, 1);
  io.DeltaTime = static_cast<float>(std::clamp(input.dt_s, 1e-4, 0.5));
  io.MousePos = input.cursor_px && Drawable(*input.cursor_px) ? ToImGui(*input.cursor_px)
                                                              : ImVec2(-FLT_MAX, -FLT_MAX);
  for (size_t b = 0; b < input.buttons.size(); ++b) io.MouseDown[b] = input.buttons[b];
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  if (scene.overlay.guide) DrawGuide(*ImGui::GetBackgroundDrawList(), *scene.overlay.guide);
  DrawLayers(*ImGui::GetBackgroundDrawList(), scene, toggles);
  DrawPanels(scene, toggles);
  ImGui::Render();
  // ImGui's backend puts its row 0 at the top of the framebuffer, GL's last row; the output
  // image keeps image row 0 in GL row 0. Mirroring the draw data's y (vertices and clip
  // rectangles) undoes that, so ImGui draws straight into the output image.
  ImDrawData* data = ImGui::GetDrawData();
  const auto h = static_cast<float>(size.y);
  for (int l = 0; l < data->CmdListsCount; ++l) {
    ImDrawList& list = *data->CmdLists[l];
    for (ImDrawVert& v : list.VtxBuffer) v.pos.y = h - v.pos.y;
    for (ImDrawCmd& c : list.CmdBuffer)
      c.ClipRect = ImVec4(c.ClipRect.x, h - c.ClipRect.w, c.ClipRect.z, h - c.ClipRect.y);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, output_fbo);
  ImGui_ImplOpenGL3_RenderDrawData(data);
  ImGui::SetCurrentContext(previous);
}

bool DebugOverlay::WantsMouse() const {
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(imgui_);
  const bool wants = ImGui::GetIO().WantCaptureMouse;
  ImGui::SetCurrentContext(previous);
  return wants;
}

}  // namespace kobito::window
