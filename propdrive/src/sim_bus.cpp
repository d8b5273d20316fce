// The simulated device on an in-process "USB bus": PropTransport over byte queues with latency,
// lost and corrupted bytes, unplug/replug and stalls.
#include "kobito/propdrive/sim_bus.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <random>

#include "common.hpp"

namespace kobito::propdrive {
namespace detail {
namespace {

// Bytes in flight, each released at its own time. Fixed capacity: a full line drops bytes, as a
// saturated link would.
class DelayLine {
 public:
  void Push(StampNs release_ns, std::uint8_t b) {
    if (size_ == items_.size()) return;
    items_[(head_ + size_++) % items_.size()] = {release_ns, b};
  }
  std::size_t PopReady(StampNs now_ns, std::span<std::uint8_t> out) {
    std::size_t n = 0;
    while (n < out.size() && size_ > 0 && items_[head_].release_ns <= now_ns) {
      out[n++] = items_[head_].byte;
      head_ = (head_ + 1) % items_.size();
      --size_;
    }
    return n;
  }
  void Clear() { head_ = size_ = 0; }

 private:
  struct Item {
    StampNs release_ns;
    std::uint8_t byte;
  };
  std::array<Item, 8192> items_{};
  std::size_t head_ = 0, size_ = 0;
};

}  // namespace

struct SimBusShared {
  SimBusShared(const SimDeviceDef& def, double can_mass_kg, const SimBusOptions& o)
      : device(def, can_mass_kg), options(o), rng(o.seed) {}

  StampNs Now() const { return options.clock ? options.clock() : SteadyNs(); }
  bool realtime() const { return !options.clock; }

  // The device runs to `now`; bytes due on either side move on. Caller holds mu.
  void Advance(StampNs now) {
    if (!plugged) return;
    device.AdvanceTo(now);
    std::array<std::uint8_t, 256> buf;
    while (std::size_t n = to_device.PopReady(now, buf)) device.Receive(std::span(buf.data(), n));
    while (std::size_t n = device.Transmit(buf))
      Pass(std::span(buf.data(), n), to_host, now + faults.delay_ms * kMs);
  }

  void Pass(std::span<const std::uint8_t> bytes, DelayLine& line, StampNs release_ns) {
    auto draw = [this] { return double(rng() >> 11) * 0x1.0p-53; };
    for (std::uint8_t b : bytes) {
      if (faults.drop_rate > 0 && draw() < faults.drop_rate) continue;
      if (faults.corrupt_rate > 0 && draw() < faults.corrupt_rate)
        b = std::uint8_t(b ^ (1u << (rng() % 8)));
      line.Push(release_ns, b);
    }
  }

  // Blocks while stalled, the device running on meanwhile (its watchdog sees a silent host).
  void WaitWhileStalled(std::unique_lock<std::mutex>& lock) {
    if (!stalled) return;
    ++stalled_calls;
    cv.notify_all();
    while (stalled) {
      cv.wait_for(lock, std::chrono::milliseconds(1));
      Advance(Now());
    }
    --stalled_calls;
  }

  void Event(HotplugEvent::Kind kind) {
    if (!options.hotplug) return;
    events.push_back({kind, options.identity.vid, options.identity.pid, options.identity.port});
    cv.notify_all();
  }

  std::mutex mu;
  std::condition_variable cv;
  SimPropDevice device;
  SimBusOptions options;
  SimLinkFaults faults;
  std::mt19937_64 rng;
  bool plugged = true;
  std::uint64_t generation = 1;  // bumped by every unplug: open handles die with it
  bool stalled = false;
  int stalled_calls = 0;
  std::vector<HotplugEvent> events;
  DelayLine to_host, to_device;
};

namespace {

class SimTransport final : public PropTransport {
 public:
  explicit SimTransport(std::shared_ptr<SimBusShared> bus) : bus_(std::move(bus)) {}

  Result<std::vector<PropDeviceInfo>> Enumerate(const PropDeviceMatch& match) override {
    std::unique_lock lock(bus_->mu);
    bus_->WaitWhileStalled(lock);
    const PropDeviceInfo& id = bus_->options.identity;
    if (!bus_->plugged || id.vid != match.vid || id.pid != match.pid ||
        (!match.serial.empty() && match.serial != id.serial))
      return std::vector<PropDeviceInfo>{};
    return std::vector<PropDeviceInfo>{id};
  }

  Result<void> Open(const PropDeviceInfo& device) override {
    std::unique_lock lock(bus_->mu);
    bus_->WaitWhileStalled(lock);
    if (!bus_->plugged || device.port != bus_->options.identity.port)
      return Fail(Describe(device), "cannot open: no such device");
    open_generation_ = bus_->generation;
    return {};
  }

  void Close() override { open_generation_ = 0; }
  bool is_open() const override { return open_generation_ != 0; }

  IoResult Write(std::span<const std::uint8_t> bytes, int /*timeout_ms*/) override {
    std::unique_lock lock(bus_->mu);
    bus_->WaitWhileStalled(lock);
    const StampNs now = bus_->Now();
    if (!Linked()) return {IoStatus::kNoDevice, 0, "unplugged"};
    bus_->Pass(bytes, bus_->to_device, now + bus_->faults.delay_ms * kMs);
    bus_->Advance(now);
    return {IoStatus::kOk, bytes.size()};
  }

  IoResult Read(std::span<std::uint8_t> buffer, int timeout_ms) override {
    std::unique_lock lock(bus_->mu);
    bus_->WaitWhileStalled(lock);
    StampNs now = bus_->Now();
    const StampNs deadline = now + std::max(timeout_ms, 1) * kMs;
    for (;;) {
      if (!Linked()) return {IoStatus::kNoDevice, 0, "unplugged"};
      bus_->Advance(now);
      if (std::size_t n = bus_->to_host.PopReady(now, buffer)) return {IoStatus::kOk, n};
      if (!bus_->realtime() || now >= deadline) return {IoStatus::kTimeout, 0};
      bus_->cv.wait_for(lock, std::chrono::milliseconds(1));
      now = bus_->Now();
    }
  }

  bool has_hotplug() const override { return bus_->options.hotplug; }

  void PollEvents(int timeout_ms, std::vector<HotplugEvent>& out) override {
    std::unique_lock lock(bus_->mu);
    bus_->WaitWhileStalled(lock);
    if (bus_->realtime() && bus_->events.empty() && timeout_ms > 0)
      bus_->cv.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                        [this] { return !bus_->events.empty(); });
    bus_->Advance(bus_->Now());
    out.insert(out.end(), bus_->events.begin(), bus_->events.end());
    bus_->events.clear();
  }

 private:
  bool Linked() const {
    return bus_->plugged && open_generation_ != 0 && open_generation_ == bus_->generation;
  }
  std::shared_ptr<SimBusShared> bus_;
  std::uint64_t open_generation_ = 0;
};

}  // namespace
}  // namespace detail

SimPropBus::SimPropBus(const SimDeviceDef& def, double can_mass_kg, const SimBusOptions& options)
    : shared_(std::make_shared<detail::SimBusShared>(def, can_mass_kg, options)) {}

SimPropBus::~SimPropBus() = default;

std::unique_ptr<PropTransport> SimPropBus::Transport() {
  return std::make_unique<detail::SimTransport>(shared_);
}

void SimPropBus::Plug(bool plugged) {
  std::lock_guard lock(shared_->mu);
  if (plugged == shared_->plugged) return;
  shared_->plugged = plugged;
  if (plugged) {
    shared_->device.PowerCycle();
    shared_->Event(HotplugEvent::Kind::kArrived);
  } else {
    ++shared_->generation;
    shared_->to_host.Clear();
    shared_->to_device.Clear();
    shared_->Event(HotplugEvent::Kind::kLeft);
  }
  shared_->cv.notify_all();
}

void SimPropBus::SetFaults(const SimLinkFaults& faults) {
  std::lock_guard lock(shared_->mu);
  shared_->faults = faults;
}

void SimPropBus::Stall(bool stalled) {
  std::lock_guard lock(shared_->mu);
  shared_->stalled = stalled;
  shared_->cv.notify_all();
}

void SimPropBus::WaitUntilStalled() {
  std::unique_lock lock(shared_->mu);
  shared_->cv.wait(lock, [this] { return shared_->stalled_calls > 0; });
}

int SimPropBus::blocked_transfers() const {
  std::lock_guard lock(shared_->mu);
  return shared_->stalled_calls;
}

void SimPropBus::AdvanceTo(StampNs now_ns) {
  std::lock_guard lock(shared_->mu);
  shared_->Advance(now_ns);
}

SimStage SimPropBus::stage() const {
  std::lock_guard lock(shared_->mu);
  return shared_->device.stage();
}

SimCan SimPropBus::can() const {
  std::lock_guard lock(shared_->mu);
  return shared_->device.can();
}

wire::DecoderCounters SimPropBus::device_received() const {
  std::lock_guard lock(shared_->mu);
  return shared_->device.received();
}

int SimPropBus::stop_ms() const {
  std::lock_guard lock(shared_->mu);
  return shared_->device.stop_ms();
}

void SimPropBus::PlaceCan(glm::dvec2 p_xz_m, double yaw_rad) {
  std::lock_guard lock(shared_->mu);
  shared_->device.PlaceCan(p_xz_m, yaw_rad);
}

void SimPropBus::HoldCan(bool held) {
  std::lock_guard lock(shared_->mu);
  shared_->device.HoldCan(held);
}

}  // namespace kobito::propdrive
