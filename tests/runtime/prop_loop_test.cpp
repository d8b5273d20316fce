// Issue 6's acceptance of the closed prop-drive loop in `kobito demo`, headless: the demo's wiring
// (synthetic camera -> tracker -> pipeline with the coupling -> PropLoop -> driver -> simulated
// device, whose magnet moves the can the camera films) through the installation's FrameLoop. A
// crowd of Kobitos pushes and the real can follows the virtual one, never yielding; a hand stops
// the can on the table, or a visitor picks it up, and the drive yields; nobody touches it and it
// stays put. And `kobito run`'s start without a transform or a device: visual-only, said once.
#include "kobito/runtime/prop_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <glm/geometric.hpp>
#include <sstream>
#include <thread>

#include "kobito/runtime/demo_drive.hpp"
#include "kobito/runtime/frame_loop.hpp"
#include "kobito/runtime/installation.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/synthetic_scene.hpp"
#include "temp_dir.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

glm::dvec2 Xz(const glm::dvec3& p) { return {p.x, p.z}; }

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}
double Max(const std::vector<double>& v) {
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

// What one frame showed: the real can where the camera filmed it, what the tracker made of it,
// and after the pipeline's step the coupling's virtual can and the device.
struct FrameSample {
  double t_s = 0;
  glm::dvec2 real_m{0.0};  // the device's can at the frame's exposure
  tr::PropState prop;
  sim::DriveView drive;
  propdrive::SimStage stage;
  glm::dvec2 magnet_m{0.0};  // the stage's magnet on the table top
  CanHolder holder = CanHolder::kTable;
};

// `kobito demo`'s loop without a window, on `scenario`, with the visitor's first visit at
// `first_visit_s`.
class ClosedDemo {
 public:
  ClosedDemo(const char* scenario, double first_visit_s) {
    auto inst = LoadInstallation({});
    EXPECT_TRUE(inst) << inst.error().message();
    inst_ = std::move(*inst);
    auto scene = LoadSyntheticSceneDef(inst_.def.data.synthetic);
    EXPECT_TRUE(scene);
    fps_ = scene->motion.fps;
    auto source = tr::OpenSyntheticSource(inst_.tracking, *scene, inst_.table_top_m(), 0);
    EXPECT_TRUE(source);
    source_ = std::move(*source);
    auto detector = tr::TagDetector::Create(inst_.tracking.detector);
    EXPECT_TRUE(detector);
    detector_.emplace(std::move(*detector));
    const DemoGeometry geometry{inst_.table_top_m(), inst_.sim.world.can_size_m,
                                inst_.sim.character.height_m};
    auto visitor = LoadVisitorDef(inst_.def.data.visitor, geometry);
    EXPECT_TRUE(visitor);
    visitor->first_visit_s = first_visit_s;
    visitor->drag_lift_m = 0.0;  // a hand (the pointer) holds the can on the table, not above it
    demo_world_.emplace(*visitor, geometry);
    auto drive = DemoDrive::Create(inst_.def.data.prop_drive, inst_.sim.world,
                                   demo_world_->T_table_can(), log_);
    EXPECT_TRUE(drive) << drive.error().message();
    drive_ = std::move(*drive);
    auto pipeline =
        Pipeline::Create(inst_.sim, {.scenario = scenario, .drive = drive_->loop().reach()});
    EXPECT_TRUE(pipeline) << pipeline.error().message();
    pipeline_.emplace(std::move(*pipeline));
  }

  // Runs `seconds` of frames, collecting a FrameSample per frame. From the first frame after one
  // for which `hold_when` is true, a hand holds the can still where it is on the table.
  std::vector<FrameSample> Run(double seconds,
                               const std::function<bool(const FrameSample&)>& hold_when = {}) {
    tr::Tracker tracker(inst_.tracking);
    const sim::World& world = pipeline_->world();
    std::vector<Pose> kobitos(size_t(world.kobito_count()));
    std::vector<FrameSample> samples;
    FrameSample next;
    bool held = false;
    CameraDetections camera("synthetic camera", *source_, *detector_, [&](std::int64_t frame) {
      for (int k = 0; k < world.kobito_count(); ++k)
        kobitos[size_t(k)] = world.kobito(k).T_table_body;
      next.t_s = double(frame) / fps_;
      if (!held && hold_when && !samples.empty() && hold_when(samples.back())) {
        const glm::dvec2 at = drive_->can().p_xz_m;
        demo_world_->SetPointer(glm::dvec3(at.x, 0.0, at.y));
        held = true;
      }
      source_->SetCanPose(drive_->Film(*demo_world_, next.t_s, kobitos));
      next.real_m = drive_->can().p_xz_m;
      next.holder = demo_world_->holder();
    });
    FrameLoop loop({.max_frames = std::int64_t(std::llround(seconds * fps_)), .timing_every_s = 0},
                   camera, tracker, &*pipeline_, log_,
                   {.drive = &drive_->loop(), .command = [&](const FrameResult& result) {
                      next.prop = result.track.prop;
                      next.drive = world.drive(0);
                      next.stage = drive_->stage();
                      next.magnet_m = drive_->magnet_xz_m();
                      samples.push_back(next);
                      return Result<void>();
                    }});
    auto ran = loop.Run();
    EXPECT_TRUE(ran) << ran.error().message();
    return samples;
  }

  const Installation& inst() const { return inst_; }
  const DemoDrive& drive() const { return *drive_; }

 private:
  Installation inst_;
  double fps_ = 30;
  Logger log_{LogLevel::kWarn};
  std::unique_ptr<tr::SyntheticSource> source_;
  std::optional<tr::TagDetector> detector_;
  std::optional<Pipeline> pipeline_;
  std::optional<DemoWorld> demo_world_;
  std::unique_ptr<DemoDrive> drive_;
};

// The virtual can's position at `t_s`, linearly between the frames' (the real can is expected
// where the virtual can was follow_lag_s earlier: docs/prop-coupling.md).
glm::dvec2 VirtualAt(const std::vector<FrameSample>& s, size_t upto, double t_s) {
  for (size_t i = upto; i > 0; --i)
    if (s[i - 1].t_s <= t_s) {
      const FrameSample& a = s[i - 1];
      const FrameSample& b = s[i];
      const double f = std::clamp((t_s - a.t_s) / (b.t_s - a.t_s), 0.0, 1.0);
      return glm::mix(Xz(a.drive.T_table_can.p), Xz(b.drive.T_table_can.p), f);
    }
  return Xz(s[0].drive.T_table_can.p);
}

// The demo's three seeking Kobitos and no visitor: they push the can, and the device's magnet
// takes the real can where the virtual can goes. Nobody holds it, so the drive never yields: not
// while the can speeds up under the crowd, nor when they push it to the edge of the drive's
// workspace (z = 0.34 m, from 6.9 s on), where the virtual can stops as the real one must.
TEST(PropLoop, KobitosPushTheDemosRealCanAndItFollowsTheVirtualCanWithoutYielding) {
  ClosedDemo demo("demo", 1e9);
  const WorldDef& world = demo.inst().sim.world;
  const double lag_s = world.coupling.follow_lag_s;
  auto config = LoadPropDriveDef(demo.inst().def.data.prop_drive);
  ASSERT_TRUE(config) << config.error().message();
  const glm::dvec2 reach_m =
      glm::dvec2(world.table_size_m.x, world.table_size_m.z) / 2.0 - config->drive.margin_m;
  const std::vector<FrameSample> s = demo.Run(12.0);
  ASSERT_FALSE(s.empty());
  std::vector<double> follow_mm, same_time_mm, tracked_mm;
  double pushed_s = 0, beyond_reach_m = 0, max_departure_m = 0;
  for (size_t i = 1; i < s.size(); ++i) {
    if (s[i].prop.tracked)
      tracked_mm.push_back(1e3 * glm::distance(Xz(s[i].prop.T_table_can.p), s[i].real_m));
    const glm::dvec2 beyond = glm::abs(Xz(s[i].drive.T_table_can.p)) - reach_m;
    beyond_reach_m = std::max({beyond_reach_m, beyond.x, beyond.y});
    // Both frames driving: the real can has had its target for follow_lag_s.
    if (!s[i].drive.has_target() || !s[i - 1].drive.has_target()) continue;
    if (glm::length(s[i].drive.push_n) > 0) pushed_s += 1 / 30.0;
    follow_mm.push_back(1e3 * glm::distance(s[i].real_m, VirtualAt(s, i, s[i].t_s - lag_s)));
    same_time_mm.push_back(1e3 * glm::distance(s[i].real_m, Xz(s[i].drive.T_table_can.p)));
    max_departure_m = std::max(max_departure_m, s[i].drive.departure_m);
  }
  const double travel_m = glm::distance(s.back().real_m, s.front().real_m);
  ASSERT_GT(follow_mm.size(), s.size() / 2) << "the drive drove less than half the time";
  EXPECT_EQ(s.back().drive.yields, 0) << "yielded a can nobody holds";
  EXPECT_GT(pushed_s, 1.0) << "no Kobito pushed the can";
  EXPECT_GT(travel_m, 0.2) << "the real can did not travel";
  EXPECT_LT(Median(follow_mm), 2.0);
  EXPECT_LT(Max(follow_mm), 5.0);
  EXPECT_LE(beyond_reach_m, 1e-9) << "the virtual can left the drive's workspace";
  // The can slides for most of the run (2-8 cm/s); the prop state is the can at its exposure.
  EXPECT_LT(Median(tracked_mm), 1.0) << "the tracked can is not where the real can is";
  RecordProperty("travel_mm", int(travel_m * 1e3));
  RecordProperty("pushed_ms", int(pushed_s * 1e3));
  RecordProperty("follow_median_um", int(Median(follow_mm) * 1e3));
  RecordProperty("follow_max_um", int(Max(follow_mm) * 1e3));
  RecordProperty("same_time_median_um", int(Median(same_time_mm) * 1e3));
  RecordProperty("same_time_max_um", int(Max(same_time_mm) * 1e3));
  RecordProperty("tracked_median_um", int(Median(tracked_mm) * 1e3));
  RecordProperty("tracked_max_um", int(Max(tracked_mm) * 1e3));
  RecordProperty("max_departure_um", int(max_departure_m * 1e6));
  RecordProperty("yields", int(s.back().drive.yields));
}

// The crowd pushes the can at more than 5 cm/s and a hand stops it on the table (the device's can
// held still, SimPropBus::HoldCan; not lifted, so only the departure can tell): the drive yields
// within 200 ms and drives nothing while the hand holds it (0.6 s, less than resume_s).
TEST(PropLoop, AHandHoldingThePushedCanOnTheTableMakesTheDriveYieldWithin200ms) {
  ClosedDemo demo("demo", 1e9);
  const double watched_s = 0.6;
  std::vector<FrameSample> s = demo.Run(10.0, [](const FrameSample& f) {
    return f.t_s >= 3.0 && f.drive.has_target() && glm::length(f.drive.v_m_s) > 0.05;
  });
  auto hold = std::find_if(s.begin(), s.end(),
                           [](const FrameSample& f) { return f.holder == CanHolder::kPointer; });
  ASSERT_NE(hold, s.end()) << "the Kobitos never pushed the can at 5 cm/s after 3 s";
  const double hold_s = hold->t_s;
  s.erase(
      std::find_if(hold, s.end(), [&](const FrameSample& f) { return f.t_s > hold_s + watched_s; }),
      s.end());
  hold = std::find_if(s.begin(), s.end(),
                      [](const FrameSample& f) { return f.holder == CanHolder::kPointer; });
  RecordProperty("hold_ms", int(std::lround(1e3 * hold_s)));
  ASSERT_NE(hold, s.begin());
  ASSERT_TRUE(std::prev(hold)->drive.has_target()) << "not driving when the hand came";
  const auto yielded = std::find_if(hold, s.end(), [](const FrameSample& f) {
    return f.drive.state == sim::DriveState::kYielded;
  });
  ASSERT_NE(yielded, s.end()) << "the drive never yielded to the hand";
  const double yield_ms = 1e3 * (yielded->t_s - hold->t_s);
  EXPECT_LE(yield_ms, 200.0);
  EXPECT_EQ(s.back().drive.yields, 1);
  for (auto f = yielded; f != s.end(); ++f)
    EXPECT_FALSE(f->drive.has_target()) << "drives the held can at " << f->t_s;
  const double held_drift_m = glm::distance(s.back().real_m, hold->real_m);
  EXPECT_LT(held_drift_m, 1e-4) << "the hand did not hold the can";
  RecordProperty("yield_ms", int(std::lround(yield_ms)));
  RecordProperty("virtual_speed_at_hold_mm_s",
                 int(1e3 * glm::length(std::prev(hold)->drive.v_m_s)));
  RecordProperty("departure_at_yield_um", int(1e6 * std::prev(yielded)->drive.departure_m));
}

// The scripted visitor picks the can up (DemoWorld's first visit) while the drive drives it: the
// coupling yields (its target the tracked can, magnet off) and the device's magnet is released,
// each within 200 ms of the hand taking the can.
TEST(PropLoop, AVisitorPickingTheCanUpMakesTheDriveYieldWithin200ms) {
  const double visit_s = 5.0;
  ClosedDemo demo("demo", visit_s);
  const std::vector<FrameSample> s = demo.Run(visit_s + 1.0);
  const auto hold = std::find_if(
      s.begin(), s.end(), [](const FrameSample& f) { return f.holder == CanHolder::kVisitor; });
  ASSERT_NE(hold, s.end()) << "the visitor never came";
  ASSERT_NE(hold, s.begin());
  ASSERT_TRUE(std::prev(hold)->drive.has_target()) << "not driving when the visitor came";
  ASSERT_TRUE(std::prev(hold)->stage.magnet_on);
  const auto yielded = std::find_if(hold, s.end(), [](const FrameSample& f) {
    return f.drive.state == sim::DriveState::kYielded;
  });
  const auto released =
      std::find_if(hold, s.end(), [](const FrameSample& f) { return !f.stage.magnet_on; });
  ASSERT_NE(yielded, s.end());
  ASSERT_NE(released, s.end());
  const double yield_ms = 1e3 * (yielded->t_s - hold->t_s);
  const double release_ms = 1e3 * (released->t_s - hold->t_s);
  EXPECT_LE(yield_ms, 200.0);
  EXPECT_LE(release_ms, 200.0);
  // Carried, the can is never driven: the stage only follows it, magnet off.
  for (auto f = yielded; f != s.end() && f->holder == CanHolder::kVisitor; ++f)
    EXPECT_FALSE(f->drive.has_target()) << "drives the visitor's can at " << f->t_s;
  RecordProperty("yield_ms", int(std::lround(yield_ms)));
  RecordProperty("magnet_off_ms", int(std::lround(release_ms)));
  RecordProperty("virtual_speed_at_hold_mm_s",
                 int(1e3 * glm::length(std::prev(hold)->drive.v_m_s)));
}

// Nobody at the can (one Kobito stands aside): with the drive driving, the magnet on under it,
// the real can moves less than 1 mm in 10 s (the device's magnet holds a can within its range).
TEST(PropLoop, WithNobodyAtTheCanTheRealCanStaysWithin1mmFor10s) {
  ClosedDemo demo("demo-still", 1e9);
  const std::vector<FrameSample> s = demo.Run(10.0);
  ASSERT_FALSE(s.empty());
  double worst_m = 0, driving_s = 0, magnet_off_m = 0;
  for (const FrameSample& f : s) {
    worst_m = std::max(worst_m, glm::distance(f.real_m, s.front().real_m));
    if (f.drive.has_target() && f.stage.magnet_on) {
      driving_s += 1 / 30.0;
      magnet_off_m = std::max(magnet_off_m, glm::distance(f.magnet_m, f.real_m));
    }
  }
  EXPECT_LT(magnet_off_m, 0.005) << "the magnet was not under the can";
  EXPECT_GT(driving_s, 5.0) << "the drive was not holding the can on its magnet";
  EXPECT_LT(worst_m, 0.001);
  RecordProperty("worst_um", int(worst_m * 1e6));
  RecordProperty("driving_ms", int(driving_s * 1e3));
  RecordProperty("magnet_off_um", int(magnet_off_m * 1e6));
}

std::string Read(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int Count(const std::string& text, const std::string& part) {
  int n = 0;
  for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// What `kobito run` has when it starts the prop drive: the default installation and a log file
// of the test's own.
struct RunStart {
  struct Parts {
    Result<Installation> inst = LoadInstallation({});
    std::filesystem::path file = test_support::FreshDir("log") / "kobito.log";
    Result<Logger> log = Logger::Open({.file = file, .max_file_bytes = 1'000'000}, false);
  } parts;
  bool ready = parts.inst && parts.log;
};

// `kobito run` before a site calibration has its [actuator]: visual-only, said once.
TEST(PropLoop, RunWithoutAStageTransformIsVisualOnlyAndSaysSo) {
  RunStart run;
  ASSERT_TRUE(run.ready);
  auto& [inst, file, log] = run.parts;
  bool opened = false;
  auto started =
      StartLivePropLoop(inst->def.data.prop_drive, inst->sim.world, std::nullopt, *log, [&] {
        opened = true;
        return Result<std::unique_ptr<propdrive::PropTransport>>(nullptr);
      });
  ASSERT_TRUE(started) << started.error().message();
  EXPECT_EQ(*started, nullptr);
  EXPECT_FALSE(opened) << "looked for a device it could not drive";
  EXPECT_EQ(Count(Read(file), "running visual-only"), 1) << Read(file);
}

// `kobito run` with a transform but no device plugged in: the driver runs on its own thread,
// reports no device and visual-only once, and the frame loop's commands go nowhere.
TEST(PropLoop, RunWithoutTheDeviceIsVisualOnlyAndSaysSoOnce) {
  RunStart run;
  ASSERT_TRUE(run.ready);
  auto& [inst, file, log] = run.parts;
  auto config = LoadPropDriveDef(inst->def.data.prop_drive);
  ASSERT_TRUE(config);
  propdrive::SimPropBus bus(config->sim, inst->sim.world.can_mass_kg, {});
  bus.Plug(false);
  // Upright under the table top, 5 cm below it.
  const Pose T_table_stage = StageTransform::Similarity(0.0, 1.0, {0.0, 0.0}).ToPose(-0.05);
  auto started = StartLivePropLoop(
      inst->def.data.prop_drive, inst->sim.world, T_table_stage, *log,
      [&] { return Result<std::unique_ptr<propdrive::PropTransport>>(bus.Transport()); });
  ASSERT_TRUE(started) << started.error().message();
  ASSERT_NE(*started, nullptr);
  PropLoop& loop = **started;
  auto pipeline = Pipeline::Create(inst->sim, {.drive = loop.reach()});
  ASSERT_TRUE(pipeline) << pipeline.error().message();
  const FrameInput input;
  const FrameTiming timing;
  tr::TrackOutput out;
  out.prop.tracked = true;
  out.prop.T_table_can.p = {0.1, 0.04, 0.0};
  // Several reconnect intervals (500 ms) of frames.
  for (int i = 0; i < 60; ++i) {
    out.stamp_ns = SteadyNowNs();
    loop.Command({input, out, &*pipeline, timing});
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  const propdrive::PropDriveStatus status = loop.drive().Status();
  EXPECT_EQ(status.state, propdrive::PropDriveState::kNoDevice);
  EXPECT_TRUE(status.visual_only());
  EXPECT_EQ(status.frames_sent, 0u);
  started->reset();  // joins the driver's thread before the log is read
  EXPECT_EQ(Count(Read(file), "running visual-only"), 1) << Read(file);
  EXPECT_EQ(Count(Read(file), "no USB device 1209:0001 found"), 1) << Read(file);
}

}  // namespace
}  // namespace kobito::runtime
