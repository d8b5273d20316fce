// The demo world's scripted visitor as a visitor of the installation would see it: now and then
// the can is picked up, a Kobito is poked with it, falls and gets up again; the can is never put
// down next to a Kobito, stays in the camera's view, and the tracker reports it held while it is
// lifted. The pointer's drag overrides the visitor.
#include "kobito/runtime/demo_world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "kobito/config/data_dir.hpp"
#include "kobito/runtime/pipeline.hpp"
#include "kobito/runtime/sim_data.hpp"
#include "kobito/tracking/frame_source.hpp"
#include "kobito/tracking/projection.hpp"
#include "kobito/tracking/synthetic_scene.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;

struct Data {
  SimData sim;
  DemoGeometry geometry;
  VisitorDef visitor;
  tr::TrackingConfig tracking;
  SyntheticSceneDef scene;
};

const Data& D() {
  static const Data data = [] {
    const auto dir = DefaultDataDir();
    auto sim = LoadSimData(dir);
    EXPECT_TRUE(sim) << sim.error().message();
    Data d;
    d.sim = std::move(*sim);
    d.geometry = {{d.sim.world.table_size_m.x, d.sim.world.table_size_m.z},
                  d.sim.world.can_size_m,
                  d.sim.character.height_m};
    auto visitor = LoadVisitorDef(dir / "visitor.toml", d.geometry);
    EXPECT_TRUE(visitor) << visitor.error().message();
    d.visitor = *visitor;
    auto tracking = tr::LoadTrackingConfig(dir / "tracking/tracking.toml", d.sim.world.can_size_m);
    EXPECT_TRUE(tracking) << tracking.error().message();
    d.tracking = *tracking;
    auto scene = LoadSyntheticSceneDef(dir / "tracking/synthetic.toml");
    EXPECT_TRUE(scene) << scene.error().message();
    d.scene = *scene;
    return d;
  }();
  return data;
}

double RestHeight() { return D().geometry.can_size_m / 2; }

glm::dvec2 Xz(const glm::dvec3& p) { return {p.x, p.z}; }

// Horizontal distance from the can's centre to the nearest Kobito's middle.
double NearestKobito(const Pose& T_table_can, std::span<const Pose> kobitos) {
  double d = INFINITY;
  for (const Pose& k : kobitos)
    d = std::min(d, glm::distance(Xz(T_table_can.p),
                                  Xz(k * glm::dvec3(0, D().geometry.kobito_height_m / 2, 0))));
  return d;
}

// One camera frame of a demo run.
struct Sample {
  double t_s;
  VisitorPhase phase;
  int target;
  Pose T_table_can;           // the demo world's (the truth)
  std::vector<Pose> kobitos;  // after the frame's ticks
  std::vector<sim::Posture> postures;
  std::int64_t resets;  // Kobitos put back at their spawn pose so far (World::resets)
  bool tracked_held;    // the tracker's prop state (camera runs only)
};

// `kobito demo`'s loop for `seconds` at the synthetic camera's frame rate: the demo world places
// the can, and either the synthetic camera sees it and the tracker measures it (`camera`), or the
// demo world's pose goes to the sim as if tracked perfectly (fast enough for long runs).
std::vector<Sample> RunDemo(double seconds, bool camera) {
  const Data& d = D();
  auto pipeline = Pipeline::Create(d.sim);
  EXPECT_TRUE(pipeline) << pipeline.error().message();
  DemoWorld demo(d.visitor, d.geometry);
  std::unique_ptr<tr::SyntheticSource> source;
  std::optional<tr::TagDetector> detector;
  if (camera) {
    auto opened = tr::OpenSyntheticSource(d.tracking, d.scene, d.geometry.table_size_m, 0);
    EXPECT_TRUE(opened) << opened.error().message();
    source = std::move(*opened);
    auto created = tr::TagDetector::Create(d.tracking.detector);
    EXPECT_TRUE(created) << created.error().message();
    detector.emplace(std::move(*created));
  }
  tr::Tracker tracker(d.tracking);
  tr::Frame frame;
  std::vector<tr::TagDetection> found;
  std::vector<Pose> kobitos(size_t(pipeline->world().kobito_count()));
  std::vector<Sample> run;
  const double fps = d.scene.motion.fps;
  for (int i = 0; i < int(seconds * fps); ++i) {
    const sim::World& world = pipeline->world();
    for (size_t k = 0; k < kobitos.size(); ++k) kobitos[k] = world.kobito(int(k)).T_table_body;
    const double t_s = i / fps;
    const Pose can = demo.Update(t_s, kobitos);
    tr::TrackOutput out;
    if (camera) {
      source->SetCanPose(can);
      EXPECT_TRUE(source->Next(frame));
      out = tr::TrackFrame(*detector, tracker, frame, found);
    } else {
      out.stamp_ns = StampNs(std::llround(t_s * 1e9));
      out.frame = i;
      out.prop = {.stamp_ns = out.stamp_ns, .T_table_can = can, .tracked = true, .ever_seen = true};
    }
    pipeline->Step(out, nullptr);
    Sample s{t_s, demo.phase(), demo.target_kobito(),   can,
             {},  {},           world.resets().kobitos, out.prop.held};
    for (int k = 0; k < world.kobito_count(); ++k) {
      s.kobitos.push_back(world.kobito(k).T_table_body);
      s.postures.push_back(world.kobito(k).ai.posture);
    }
    run.push_back(std::move(s));
  }
  return run;
}

// The end of every swing (the visitor holds still where it stopped), as {frame, Kobito}.
std::vector<std::pair<size_t, int>> Pokes(const std::vector<Sample>& run) {
  std::vector<std::pair<size_t, int>> pokes;
  for (size_t i = 1; i < run.size(); ++i)
    if (run[i].phase == VisitorPhase::kHold && run[i - 1].phase == VisitorPhase::kSwing)
      pokes.emplace_back(i, run[i].target);
  return pokes;
}

// What became of Kobito `k` poked at frame `poke`: it left the normal posture within 1 s (fell,
// or caught itself in balance) and came back to it by itself (not by being reset).
struct Outcome {
  double fell_s = -1, upright_s = -1;
  bool lay = false;  // it fell down and stood up (settle, standup) rather than caught itself
};
Outcome OutcomeOf(const std::vector<Sample>& run, size_t poke, int k) {
  Outcome o;
  const auto posture = [&](size_t i) { return run[i].postures[size_t(k)]; };
  size_t i = poke;
  while (i < run.size() && run[i].t_s < run[poke].t_s + 1.0 && posture(i) == sim::Posture::kNormal)
    ++i;
  if (i == run.size() || posture(i) == sim::Posture::kNormal) return o;
  o.fell_s = run[i].t_s;
  for (; i < run.size() && posture(i) != sim::Posture::kNormal; ++i) {
    if (run[i].resets != run[i - 1].resets) return o;
    o.lay |= posture(i) == sim::Posture::kStandup;
  }
  if (i < run.size() && run[i].resets == run[i - 1].resets) o.upright_s = run[i].t_s;
  return o;
}

// Every corner of the can inside the synthetic camera's image.
bool CanInView(const Pose& T_table_can) {
  const tr::SceneTruth truth = tr::ScriptedTruth(D().scene.motion, D().geometry.can_size_m, 0);
  const Pose T_camera_table = tr::Inverse(truth.T_table_camera);
  const double h = D().geometry.can_size_m / 2;
  const auto& c = D().tracking.camera;
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 p_can{corner & 1 ? h : -h, corner & 2 ? h : -h, corner & 4 ? h : -h};
    const glm::dvec3 p_camera = T_camera_table * (T_table_can * p_can);
    const glm::dvec2 px = tr::Project(c, p_camera);
    if (p_camera.z <= 0 || px.x < 0 || px.y < 0 || px.x > c.width_px - 1 || px.y > c.height_px - 1)
      return false;
  }
  return true;
}

// 60 s of the demo with the real sim: every Kobito is poked, falls and gets up; every put-down is
// clear of the Kobitos; nobody is launched; the camera sees the can throughout.
TEST(DemoWorld, VisitorPokesEachKobitoWhichFallsAndStandsUpAgain) {
  const auto run = RunDemo(60.0, /*camera=*/false);
  const auto pokes = Pokes(run);
  std::vector<int> got_up(run.front().kobitos.size());
  int fell = 0, lay = 0;
  for (auto [frame, k] : pokes) {
    const Outcome o = OutcomeOf(run, frame, k);
    std::printf(
        "  Kobito %d poked at %.2f s: left the normal posture at %.2f s, back at %.2f s%s\n", k,
        run[frame].t_s, o.fell_s, o.upright_s, o.lay ? " (fell and stood up)" : "");
    fell += o.fell_s >= 0;
    lay += o.lay && o.upright_s >= 0;
    got_up[size_t(k)] += o.upright_s >= 0;
  }
  std::printf("%zu pokes in %.0f s: %d knocked the Kobito off balance, %d over and up again\n",
              pokes.size(), run.back().t_s, fell, lay);
  for (size_t k = 0; k < got_up.size(); ++k)
    EXPECT_GT(got_up[k], 0) << "Kobito " << k << " was never poked over and got up again";
  EXPECT_EQ(fell, int(pokes.size())) << "every poke knocks the Kobito off balance";
  // No poke runs a Kobito off the table or spins it up past the sim's limits: a reset (put back
  // at its spawn pose) is what a visitor would see as a Kobito teleporting.
  EXPECT_EQ(run.back().resets, 0) << "Kobitos reset after pokes";
  int put_downs = 0;
  double nearest_put_down = INFINITY;
  for (size_t i = 0; i < run.size(); ++i) {
    const Sample& s = run[i];
    ASSERT_TRUE(CanInView(s.T_table_can)) << "can out of view at " << s.t_s << " s";
    if (i > 0 && run[i - 1].phase == VisitorPhase::kPutDown && s.phase == VisitorPhase::kAway) {
      ++put_downs;
      nearest_put_down = std::min(nearest_put_down, NearestKobito(s.T_table_can, s.kobitos));
      EXPECT_NEAR(s.T_table_can.p.y, RestHeight(), 1e-9);
    }
  }
  std::printf("%d put-downs, the nearest Kobito %.3f m from the can\n", put_downs,
              nearest_put_down);
  EXPECT_GE(put_downs, 3);
  EXPECT_GT(nearest_put_down, 0.12);
}

// The first visit (picked up at 3 s, put down before 6 s) through the synthetic camera and the
// tracker: the prop state says "held" whenever the can is lifted and not while it rests, and the
// poke, seen through the tracker, still knocks the Kobito off balance.
TEST(DemoWorld, TrackerReportsTheCanHeldWhileLiftedAndThePokeLands) {
  const auto run = RunDemo(7.0, /*camera=*/true);
  const double held_above = D().tracking.prop.held_above_m;
  int lifted = 0, resting = 0;
  for (size_t i = 5; i < run.size(); ++i) {
    const double y = run[i].T_table_can.p.y - RestHeight();
    // Beside the thresholds the One Euro filter may take a frame or two.
    bool rested = true;
    for (size_t j = i - 5; j <= i; ++j) rested &= run[j].T_table_can.p.y == RestHeight();
    if (y > 2 * held_above) {
      ++lifted;
      EXPECT_TRUE(run[i].tracked_held) << "lifted " << y << " m at " << run[i].t_s << " s";
    } else if (rested && run[i].t_s > 2.0) {
      ++resting;
      EXPECT_FALSE(run[i].tracked_held) << "resting at " << run[i].t_s << " s";
    }
  }
  std::printf("%d frames lifted, %d resting\n", lifted, resting);
  EXPECT_GT(lifted, 30);
  EXPECT_GT(resting, 30);
  const auto pokes = Pokes(run);
  ASSERT_FALSE(pokes.empty()) << "no poke in the first visit";
  const Outcome o = OutcomeOf(run, pokes.front().first, pokes.front().second);
  std::printf("Kobito %d poked at %.2f s: left the normal posture at %.2f s\n",
              pokes.front().second, run[pokes.front().first].t_s, o.fell_s);
  EXPECT_GE(o.fell_s, 0) << "the poke did not knock the Kobito off balance";
}

// Static stand-ins for Kobitos, for the visitor alone.
std::vector<Pose> Standing(std::initializer_list<glm::dvec2> xz) {
  std::vector<Pose> out;
  for (glm::dvec2 p : xz) out.push_back({{p.x, 0, p.y}, {1, 0, 0, 0}});
  return out;
}

TEST(DemoWorld, SameSeedSameVisitorAnotherSeedAnother) {
  auto script = [](std::uint64_t seed) {
    VisitorDef def = D().visitor;
    def.seed = seed;
    DemoWorld demo(def, D().geometry);
    const auto kobitos = Standing({{-0.2, 0.1}, {0.2, 0.0}, {0.0, -0.1}});
    std::vector<glm::dvec3> out;
    for (int i = 0; i < 30 * 40; ++i) out.push_back(demo.Update(i / 30.0, kobitos).p);
    return out;
  };
  EXPECT_TRUE(script(1) == script(1));
  EXPECT_FALSE(script(1) == script(2));
}

// A Kobito that follows the can (as the AI's do) never gets it put down onto itself.
TEST(DemoWorld, CanIsNotPutDownOntoAKobitoThatFollowsIt) {
  DemoWorld demo(D().visitor, D().geometry);
  std::vector<Pose> kobitos = Standing({{0.0, -0.1}, {0.25, 0.15}});
  int put_downs = 0;
  VisitorPhase last = demo.phase();
  for (int i = 0; i < 30 * 90; ++i) {
    const Pose& can = demo.Update(i / 30.0, kobitos);
    if (last == VisitorPhase::kPutDown && demo.phase() == VisitorPhase::kAway) {
      ++put_downs;
      EXPECT_GE(NearestKobito(can, kobitos), D().visitor.clearance_m) << "at " << i / 30.0 << " s";
    }
    last = demo.phase();
    // Kobito 0 goes for the can as the AI does (docs/character-ai.md): it runs at 0.3 m/s when
    // farther than 30 cm, else walks at 0.15 m/s, until it touches the can.
    const glm::dvec2 to = Xz(can.p) - Xz(kobitos[0].p);
    const double speed = glm::length(to) > 0.3 ? 0.3 : 0.15;
    if (glm::length(to) > 0.06)
      kobitos[0].p += glm::dvec3(to.x, 0, to.y) * (speed / 30.0 / glm::length(to));
  }
  EXPECT_GE(put_downs, 5);
}

TEST(DemoWorld, PointerDragOverridesTheVisitorAndTheCanRestsWhereLeft) {
  DemoWorld demo(D().visitor, D().geometry);
  const auto kobitos = Standing({{-0.25, 0.15}, {0.25, 0.15}, {0.0, -0.12}});
  int i = 0;
  auto t = [&] { return i / 30.0; };
  while (demo.phase() != VisitorPhase::kCarry && i < 30 * 20) demo.Update(t(), kobitos), ++i;
  ASSERT_EQ(demo.phase(), VisitorPhase::kCarry);
  EXPECT_EQ(demo.holder(), CanHolder::kVisitor);
  const glm::dvec3 pointer{0.3, 0.0, 0.25};
  demo.SetPointer(pointer);
  for (int n = 0; n < 30; ++n) demo.Update(t(), kobitos), ++i;
  EXPECT_EQ(demo.holder(), CanHolder::kPointer);
  EXPECT_EQ(demo.phase(), VisitorPhase::kAway);
  const glm::dvec3 dragged = demo.T_table_can().p;
  EXPECT_NEAR(dragged.x, pointer.x, 1e-9);
  EXPECT_NEAR(dragged.z, pointer.z, 1e-9);
  EXPECT_NEAR(dragged.y, RestHeight() + D().visitor.drag_lift_m, 1e-9);
  // Beyond the table's edge the can stops at it.
  demo.SetPointer(glm::dvec3{2.0, 0.0, 0.25});
  for (int n = 0; n < 30; ++n) demo.Update(t(), kobitos), ++i;
  const double edge_x = D().geometry.table_size_m.x / 2 - D().geometry.can_size_m / 2;
  EXPECT_NEAR(demo.T_table_can().p.x, edge_x, 1e-9);
  demo.SetPointer(std::nullopt);
  demo.Update(t(), kobitos), ++i;
  EXPECT_EQ(demo.holder(), CanHolder::kTable);
  const Pose left = demo.T_table_can();
  EXPECT_NEAR(left.p.y, RestHeight(), 1e-9);
  const int released = i;
  while (demo.phase() == VisitorPhase::kAway && i < released + 30 * 20)
    demo.Update(t(), kobitos), ++i;
  EXPECT_GE(i - released, int(D().visitor.rest_s.x * 30)) << "the visitor came back too soon";
}

// The prop drive moves the resting can: the visitor picks it up from there; while the visitor
// carries it, the drive's idea of it is ignored.
TEST(DemoWorld, CanMovedOnTheTableIsPickedUpFromWhereItWasMoved) {
  DemoWorld demo(D().visitor, D().geometry);
  const auto kobitos = Standing({{-0.25, 0.15}, {0.25, 0.15}, {0.0, -0.12}});
  const Pose moved{{0.07, RestHeight(), -0.03}, {1, 0, 0, 0}};
  int i = 0;
  while (demo.holder() == CanHolder::kTable && i < 30 * 20) {
    demo.MovedOnTable(moved);
    demo.Update(i / 30.0, kobitos), ++i;
  }
  ASSERT_EQ(demo.phase(), VisitorPhase::kPickUp);
  EXPECT_NEAR(demo.T_table_can().p.x, moved.p.x, 1e-9);
  EXPECT_NEAR(demo.T_table_can().p.z, moved.p.z, 1e-9);
  demo.Update(i / 30.0, kobitos);
  EXPECT_GT(demo.T_table_can().p.y, RestHeight());
  EXPECT_NEAR(demo.T_table_can().p.x, moved.p.x, 1e-9);
  const Pose carried = demo.T_table_can();
  demo.MovedOnTable({{0.2, RestHeight(), 0.1}, {1, 0, 0, 0}});
  EXPECT_EQ(demo.T_table_can().p, carried.p);
}

}  // namespace
}  // namespace kobito::runtime
