// Fault injection (docs/faults.md): the spec's errors name the item and the field; every kind of
// fault injected into a short headless `kobito demo` leaves it running, and it recovers (frames
// again, the camera's pose known again, the prop drive reconnected, the NaN Kobito reset), as its
// counters and its log say; through the V4L2 seam the source itself reopens the camera.
#include "kobito/runtime/faults.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "../run_kobito.hpp"
#include "../tracking/fake_v4l2.hpp"
#include "cli_fixture.hpp"

namespace kobito::runtime {
namespace {

namespace tr = kobito::tracking;
using test_support::RunKobito;
using test_support::Temp;

TEST(FaultSpec, ReadsPeriodicAndRandomItemsInStreamTime) {
  auto plan = ParseFaultSpec(
      "camera-unplug:every=10min,for=3s; garbage:p=0.01;slow-frame:every=45s,ms=200;"
      "drive-delay:every=1h,for=500ms,ms=0.1s;",
      7);
  ASSERT_TRUE(plan) << plan.error().message();
  ASSERT_EQ(plan->items.size(), 4u);
  EXPECT_EQ(plan->seed, 7u);
  EXPECT_EQ(plan->items[0].kind, FaultKind::kCameraUnplug);
  EXPECT_EQ(plan->items[0].every_ns, 600'000'000'000);
  EXPECT_EQ(plan->items[0].for_ns, 3'000'000'000);
  EXPECT_EQ(plan->items[1].kind, FaultKind::kGarbage);
  EXPECT_DOUBLE_EQ(plan->items[1].p, 0.01);
  EXPECT_EQ(plan->items[2].ms_ns, 200'000'000);
  EXPECT_EQ(plan->items[3].every_ns, 3'600'000'000'000);
  EXPECT_EQ(plan->items[3].for_ns, 500'000'000);
  EXPECT_EQ(plan->items[3].ms_ns, 100'000'000);
}

TEST(FaultSpec, AFullDiskIsOneWindowAtATimeOrOneEveryPeriod) {
  auto plan = ParseFaultSpec("disk-full:at=30s,for=10s;disk-full:every=1h,for=1min", 1);
  ASSERT_TRUE(plan) << plan.error().message();
  ASSERT_EQ(plan->items.size(), 2u);
  EXPECT_EQ(plan->items[0].kind, FaultKind::kDiskFull);
  EXPECT_EQ(plan->items[0].at_ns, 30'000'000'000);
  EXPECT_EQ(plan->items[0].every_ns, 0);
  EXPECT_EQ(plan->items[0].for_ns, 10'000'000'000);
  EXPECT_EQ(plan->items[1].every_ns, 3'600'000'000'000);
  auto error = [](std::string_view spec) {
    auto parsed = ParseFaultSpec(spec, 1);
    return parsed ? std::string("accepted") : parsed.error().message();
  };
  EXPECT_EQ(error("disk-full:for=10s"),
            "--faults: item 1 \"disk-full:for=10s\": at: missing (disk-full needs at or every, and "
            "for)");
  EXPECT_EQ(error("disk-full:at=5s,every=1min,for=10s"),
            "--faults: item 1 \"disk-full:at=5s,every=1min,for=10s\": every: not with at (one "
            "window at a time, or one every period)");
  EXPECT_EQ(error("disk-full:at=5s"),
            "--faults: item 1 \"disk-full:at=5s\": for: missing (disk-full needs for)");
  EXPECT_EQ(error("stall:at=5s,for=1s"),
            "--faults: item 1 \"stall:at=5s,for=1s\": at: not a field of stall (it takes every, "
            "for)");
}

TEST(FaultSpec, ErrorsNameTheItemAndTheField) {
  auto error = [](std::string_view spec) {
    auto plan = ParseFaultSpec(spec, 1);
    return plan ? std::string("accepted") : plan.error().message();
  };
  EXPECT_EQ(error("stall:every=5s,for=1s;garbage:p=2"),
            "--faults: item 2 \"garbage:p=2\": p: '2' is not a probability (more than 0, at most "
            "1)");
  EXPECT_EQ(error("camera-unplug:every=60s"),
            "--faults: item 1 \"camera-unplug:every=60s\": for: missing (camera-unplug needs "
            "every, for)");
  EXPECT_EQ(error("stall:every=5x,for=1s"),
            "--faults: item 1 \"stall:every=5x,for=1s\": every: '5x' is not a duration (e.g. 60s, "
            "500ms, 10min, 2h)");
  EXPECT_EQ(error("garbage:every=5s"),
            "--faults: item 1 \"garbage:every=5s\": every: not a field of garbage (it takes p)");
  EXPECT_EQ(error("stall:every=2s,for=2s"),
            "--faults: item 1 \"stall:every=2s,for=2s\": for: must be shorter than every (the "
            "fault would never end)");
  EXPECT_EQ(error("slow-frame:every=1s,ms=-5"),
            "--faults: item 1 \"slow-frame:every=1s,ms=-5\": ms: -5 must be more than 0 and at "
            "most 60 s");
  EXPECT_NE(error("unplug:every=1s,for=0.5s")
                .find("unknown fault 'unplug' (one of camera-unplug, "
                      "stall, drop,"),
            std::string::npos);
  EXPECT_EQ(error("nan-body:every=nan"),
            "--faults: item 1 \"nan-body:every=nan\": every: 'nan' is not a duration (e.g. 60s, "
            "500ms, 10min, 2h)");
}

TEST(DemoFaults, ABadSpecIsRefusedBeforeAnythingRuns) {
  const auto r = RunKobito("demo --headless --seconds 1 --faults 'stall:every=5s,for=1s;drop:q=1'");
  EXPECT_EQ(r.exit_code, 2) << r.text;
  EXPECT_NE(r.text.find("kobito demo: --faults: item 2 \"drop:q=1\": q: not a field of drop"),
            std::string::npos)
      << r.text;
}

// A headless demo with `faults`, its home (and so its log) in a folder of its own.
struct FaultyDemo {
  test_support::Output run;
  std::string log;
  std::string state_log;
};
FaultyDemo RunFaultyDemo(const std::string& name, double seconds, const std::string& faults) {
  const auto home = Temp(name);
  std::filesystem::remove_all(home);
  std::filesystem::create_directories(home);
  const auto state = home / "state.jsonl";
  FaultyDemo d;
  d.run = RunKobito(fmt::format("demo --headless --seconds {} --out {} --faults '{}'", seconds,
                                state.string(), faults),
                    "HOME=" + home.string());
  auto read = [](const std::filesystem::path& file) {
    std::ifstream in(file);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  d.log = read(home / ".local/state/kobito/kobito.log");
  d.state_log = read(state);
  return d;
}

TEST(DemoFaults, TheCameraUnpluggedOrStalledComesBackAndTheDemoGoesOn) {
  const auto d =
      RunFaultyDemo("faults_camera", 9, "camera-unplug:every=3s,for=1s;stall:every=4s,for=0.5s");
  ASSERT_EQ(d.run.exit_code, 0) << d.run.text;
  // 270 frames in 9 s, 30 withheld by each unplug (3 s, 6 s) and 15 by each stall (4 s, 8 s).
  EXPECT_NE(d.run.text.find("demo: 180 frames,"), std::string::npos) << d.run.text;
  EXPECT_NE(d.run.text.find("faults injected/recovered: camera-unplug 2/2, stall 2/2"),
            std::string::npos)
      << d.run.text;
  EXPECT_NE(d.run.text.find("frames more than 1 s apart with no injected outage: 0 (stream)"),
            std::string::npos)
      << d.run.text;
  EXPECT_NE(d.log.find("fault injected: camera-unplug at 3.00 s for 1.00 s (1 so far)"),
            std::string::npos)
      << d.log;
  // The first unplug (3-4 s) ends inside the stall (4-4.5 s); the second comes back on time.
  EXPECT_NE(d.log.find("fault recovered: camera-unplug at 7.00 s, 1.00 s after it was injected: "
                       "frames again (2 of 2)"),
            std::string::npos)
      << d.log;
}

// "garbage 12/11 (1 open at the end)" in the demo's summary: injected, recovered, and those the
// run ended too soon to recover from.
struct Counts {
  int injected = -1, recovered = -1, open = 0;
};
Counts Counted(const std::string& text, const std::string& kind) {
  std::smatch m;
  if (!std::regex_search(text, m,
                         std::regex("[ ,]" + kind + " ([0-9]+)/([0-9]+)( \\(([0-9]+) open)?")))
    return {};
  return {std::stoi(m[1]), std::stoi(m[2]), m[4].matched ? std::stoi(m[4]) : 0};
}

TEST(DemoFaults, GarbageTruncatedDroppedAndOccludedFramesAreSurvived) {
  const auto d =
      RunFaultyDemo("faults_frames", 8,
                    "garbage:p=0.05;truncate:p=0.05;drop:p=0.05;occlude:every=2s,for=1s,size=0.6");
  ASSERT_EQ(d.run.exit_code, 0) << d.run.text;
  for (const char* kind : {"garbage", "truncate", "drop", "occlude"}) {
    const Counts c = Counted(d.run.text, kind);
    EXPECT_GT(c.injected, 0) << kind << "\n" << d.run.text;
    EXPECT_EQ(c.recovered + c.open, c.injected) << kind << "\n" << d.run.text;
    EXPECT_LE(c.open, 1) << kind << "\n" << d.run.text;
  }
  EXPECT_EQ(Counted(d.run.text, "occlude").injected, 3);  // at 2, 4 and 6 s
  EXPECT_NE(d.log.find("fault recovered: occlude at"), std::string::npos) << d.log;
}

TEST(DemoFaults, TheDriveReconnectsAfterAnUnplugAndSurvivesBadBytes) {
  const auto d = RunFaultyDemo("faults_drive", 10,
                               "drive-unplug:every=4s,for=1s;drive-corrupt:p=0.001;"
                               "drive-drop:p=0.001;drive-delay:every=3.5s,for=0.5s,ms=100");
  ASSERT_EQ(d.run.exit_code, 0) << d.run.text;
  const Counts unplug = Counted(d.run.text, "drive-unplug");  // at 4 and 8 s
  EXPECT_EQ(unplug.injected, 2) << d.run.text;
  EXPECT_EQ(unplug.recovered, 2) << d.run.text;
  const Counts delay = Counted(d.run.text, "drive-delay");  // at 3.5 and 7 s
  EXPECT_EQ(delay.injected, 2) << d.run.text;
  EXPECT_EQ(delay.recovered, 2) << d.run.text;
  for (const char* kind : {"drive-corrupt", "drive-drop"}) {
    const Counts c = Counted(d.run.text, kind);
    EXPECT_GT(c.injected, 0) << kind << "\n" << d.run.text;
    EXPECT_EQ(c.recovered + c.open, c.injected) << kind << "\n" << d.run.text;
  }
  EXPECT_NE(d.run.text.find("prop drive (simulated device): connected"), std::string::npos)
      << d.run.text;
  EXPECT_NE(d.log.find("the prop drive reconnected (1 of 1)"), std::string::npos) << d.log;
}

TEST(DemoFaults, ANanKobitoIsResetAndASlowFrameTakesItsTime) {
  const auto d = RunFaultyDemo("faults_world", 7, "nan-body:every=2s;slow-frame:every=3s,ms=200");
  ASSERT_EQ(d.run.exit_code, 0) << d.run.text;
  EXPECT_EQ(Counted(d.run.text, "nan-body").recovered, 3) << d.run.text;  // at 2, 4 and 6 s
  EXPECT_EQ(Counted(d.run.text, "nan-body").injected, 3) << d.run.text;
  EXPECT_EQ(Counted(d.run.text, "slow-frame").recovered, 2) << d.run.text;  // at 3 and 6 s
  EXPECT_EQ(Counted(d.run.text, "slow-frame").injected, 2) << d.run.text;
  EXPECT_NE(d.run.text.find("resets after numerical blow-ups: 3 Kobitos"), std::string::npos)
      << d.run.text;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(d.run.text, m, std::regex("simulated in ([0-9.]+) s")));
  EXPECT_GE(std::stod(m[1]), 0.4);  // two frames of 200 ms
  EXPECT_FALSE(d.state_log.empty());
  EXPECT_EQ(d.state_log.find("nan"), std::string::npos) << "no NaN reaches the state log";
}

// Frames of grey 100 from the scripted camera every 33 ms of its clock, until `until_ns`; the
// stamps of those the source delivered. Every one delivered is whole.
std::vector<StampNs> Film(test_support::FakeCamera& cam, tr::FrameSource& source,
                          StampNs until_ns) {
  std::vector<StampNs> stamps;
  tr::Frame frame;
  while (cam.now < until_ns) {
    cam.Produce(100);
    auto status = source.Next(frame);
    EXPECT_TRUE(status) << status.error().message();
    if (status && *status == tr::SourceStatus::kFrame) {
      stamps.push_back(frame.stamp_ns);
      EXPECT_EQ(std::ranges::count(frame.image.pixels, 100), std::ssize(frame.image.pixels))
          << "a broken frame delivered at " << frame.stamp_ns;
    }
    cam.now += 33'000'000;
  }
  return stamps;
}

// The scripted camera behind a FaultyV4l2Device with the faults of `spec`, under the V4L2 source.
struct FaultyCamera {
  explicit FaultyCamera(std::string_view spec) : faults(*ParseFaultSpec(spec, 1), log) {
    auto opened = tr::OpenV4l2Source("/dev/video7", test_support::SmallCamera(), {},
                                     std::make_unique<FaultyV4l2Device>(
                                         std::make_unique<test_support::FakeDevice>(cam), faults));
    EXPECT_TRUE(opened) << opened.error().message();
    if (opened) source = std::move(*opened);
  }
  test_support::FakeCamera cam;  // its clock starts at 1 s
  Logger log{LogLevel::kError};
  FaultInjector faults;
  std::unique_ptr<tr::FrameSource> source;
};

TEST(FaultyV4l2Device, AnUnpluggedCameraIsReopenedByTheSourceWhenItIsBack) {
  FaultyCamera c("camera-unplug:every=3s,for=1s");
  ASSERT_TRUE(c.source);
  const auto stamps = Film(c.cam, *c.source, 8'000'000'000);
  EXPECT_EQ(c.faults.count(FaultKind::kCameraUnplug).injected, 2);  // at 3 and 6 s
  EXPECT_GE(c.cam.opens, 3) << "opened, reopened after each unplug";
  // No frame while it is gone; frames again once the source's back-off lets it reopen.
  for (StampNs t : stamps)
    EXPECT_FALSE((t >= 3'000'000'000 && t < 4'000'000'000) ||
                 (t >= 6'000'000'000 && t < 7'000'000'000))
        << t;
  EXPECT_GT(stamps.back(), 7'000'000'000);
}

TEST(FaultyV4l2Device, AStalledCameraIsReopenedAndShortFramesAreSkipped) {
  FaultyCamera c("stall:every=2s,for=1.5s;truncate:p=0.3");
  ASSERT_TRUE(c.source);
  const auto stamps = Film(c.cam, *c.source, 3'900'000'000);
  // The stall outlasts the source's stall_s (1 s): it closes and reopens the camera.
  EXPECT_EQ(c.faults.count(FaultKind::kStall).injected, 1);
  EXPECT_EQ(c.cam.opens, 2);
  // The short buffers were skipped (Film checks every frame delivered is whole), the rest came.
  EXPECT_GT(c.faults.count(FaultKind::kTruncate).injected, 5);
  EXPECT_GT(stamps.size(), 20u);
}

}  // namespace
}  // namespace kobito::runtime
