// The driver's link state machine (docs/prop-drive.md, "Driver"): look for the device, open it,
// HELLO, then every command period one setpoint through the SafetyLimiter, heartbeats, and the
// telemetry read back; any failure closes the link and the search starts again.
#include "kobito/propdrive/drive.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "common.hpp"

namespace kobito::propdrive {

namespace p = wire;
using detail::kMs;
using detail::Micro;
using detail::SteadyNs;

namespace {

constexpr int kMaxEventWaitMs = 50;  // the thread checks for a stop request at least this often

// A limit in the stage's units that cannot exceed `table_limit` on the table (rounded down).
std::uint32_t StageLimit(double table_limit, const StageTransform& T) {
  return std::uint32_t(std::clamp(std::floor(table_limit / T.Stretch() * 1e6), 0.0, 4e9));
}

std::string MatchText(const PropDeviceMatch& m) {
  return fmt::format("{:04x}:{:04x}{}", m.vid, m.pid,
                     m.serial.empty() ? "" : fmt::format(" serial {}", m.serial));
}

// What the caller and the link share; the caller's calls only copy in or out under the mutex.
struct Mailbox {
  mutable std::mutex mu;
  std::optional<CanTarget> target;
  StampNs target_ns = 0;
  StampNs stepped_now_ns = 0;  // Threading::kCallerSteps: the time of the latest Step
  PropTelemetry telemetry;
  PropDriveStatus status;
};

class Link {
 public:
  Link(const PropDriveSettings& settings, const Workspace& workspace, const StageTransform& T,
       PropTransport& transport, const PropLog& log, Mailbox& mailbox, bool own_thread)
      : settings_(settings),
        T_(T),
        transport_(transport),
        log_(log),
        mailbox_(mailbox),
        own_thread_(own_thread),
        limiter_(MakeSafetyLimits(settings, workspace)),
        heartbeat_ns_(settings.heartbeat_ms * kMs) {
    events_.reserve(16);
  }

  StampNs Now() const {
    if (own_thread_) return SteadyNs();
    std::lock_guard lock(mailbox_.mu);
    return mailbox_.stepped_now_ns;
  }

  // One turn: search while there is no device, else read, check and command.
  void Step(bool may_wait) {
    if (status_.state == PropDriveState::kNoDevice)
      Search(may_wait);
    else
      Service(may_wait);
    std::lock_guard lock(mailbox_.mu);
    status_.received = decoder_.counters();
    mailbox_.status = status_;
    mailbox_.telemetry = telemetry_;
  }

  // Stop the stage and let go of the can before closing.
  void Shutdown() {
    if (status_.state != PropDriveState::kNoDevice) {
      Queue(p::Stop{});
      Queue(p::Magnet{false});
      Flush(Now());
    }
    transport_.Close();
  }

 private:
  void Log(const std::string& line) { log_(line); }

  // Problems that persist while searching are said once, not every reconnect interval.
  void Note(const std::string& line) {
    if (line == last_note_) return;
    last_note_ = line;
    Log(line);
  }

  void Search(bool may_wait) {
    StampNs now = Now();
    const int wait_ms =
        may_wait ? int(std::clamp<StampNs>((next_search_ns_ - now) / kMs, 0, kMaxEventWaitMs)) : 0;
    events_.clear();
    transport_.PollEvents(wait_ms, events_);
    const bool arrived = std::ranges::any_of(events_, [this](const HotplugEvent& e) {
      return e.kind == HotplugEvent::Kind::kArrived && e.vid == settings_.vid &&
             e.pid == settings_.pid;
    });
    now = Now();
    if (!arrived && now < next_search_ns_) return;
    next_search_ns_ = now + settings_.reconnect_ms * kMs;
    Connect(now);
  }

  void Connect(StampNs now) {
    const PropDeviceMatch match{settings_.vid, settings_.pid, settings_.serial};
    auto found = transport_.Enumerate(match);
    if (!found) return Note(found.error().message() + "; running visual-only");
    if (found->empty()) {
      if (!absent_said_)
        Log(fmt::format("no USB device {} found; running visual-only until one is plugged in",
                        MatchText(match)));
      absent_said_ = true;
      return;
    }
    const PropDeviceInfo& device = found->front();
    if (found->size() > 1)
      Note(fmt::format("{} devices match {}; using {} (set [device] serial to choose)",
                       found->size(), MatchText(match), Describe(device)));
    if (auto opened = transport_.Open(device); !opened)
      return Note(opened.error().message() + "; running visual-only");
    device_ = device;
    status_.state = PropDriveState::kConnecting;
    hellos_ = 0;
    SendHello(now);
  }

  void SendHello(StampNs now) {
    ++hellos_;
    hello_ns_ = now;
    reply_.reset();
    decoder_.Reset();  // the reply starts the device's numbering afresh
    Queue(p::Hello{std::uint16_t(settings_.telemetry_period_ms)});
    Flush(now);
  }

  void Service(bool may_wait) {
    StampNs now = Now();
    int wait_ms = 0;
    if (may_wait)
      wait_ms = int(std::clamp<StampNs>((next_command_ns_ - now + kMs - 1) / kMs, 1,
                                        settings_.transfer_timeout_ms));
    const IoResult r = transport_.Read(rx_, wait_ms);
    now = Now();
    if (r.status == IoStatus::kNoDevice) return Lost(now, r.detail);
    if (r.status == IoStatus::kError)
      return Restart(now, fmt::format("read failed ({})", r.detail));
    std::span<const std::uint8_t> in(rx_.data(), r.bytes);
    while (auto f = decoder_.Next(in)) {
      Handle(*f, now);
      if (status_.state == PropDriveState::kNoDevice) return;
    }
    events_.clear();
    transport_.PollEvents(0, events_);
    for (const HotplugEvent& e : events_)
      if (e.kind == HotplugEvent::Kind::kLeft && device_ && e.port == device_->port)
        return Lost(now, "unplugged");

    if (status_.state == PropDriveState::kConnecting) {
      if (now - hello_ns_ <= settings_.hello_timeout_ms * kMs) return;
      if (hellos_ < settings_.hello_tries) return SendHello(now);
      Note(
          fmt::format("{} does not answer HELLO (is it a prop drive speaking protocol {}?); "
                      "trying again in {} ms",
                      Describe(*device_), p::kProtocolVersion, settings_.reconnect_ms));
      Drop(now);
      next_search_ns_ = now + settings_.reconnect_ms * kMs;
      return;
    }
    if (now - last_rx_ns_ > settings_.telemetry_timeout_ms * kMs)
      return Restart(now, fmt::format("no telemetry for {} ms", settings_.telemetry_timeout_ms));
    if (now >= next_command_ns_) {
      Command(now);
      next_command_ns_ = now + settings_.command_period_ms * kMs;
    }
  }

  void Handle(const p::Frame& f, StampNs now) {
    if (const auto* h = std::get_if<p::HelloReply>(&f.message)) {
      if (status_.state != PropDriveState::kConnecting) return;
      reply_ = *h;
      heartbeat_ns_ = settings_.heartbeat_ms * kMs;
      if (2 * settings_.heartbeat_ms > h->watchdog_ms) {
        heartbeat_ns_ = std::max<StampNs>(h->watchdog_ms / 4, 1) * kMs;
        Note(fmt::format(
            "{}: its watchdog ({} ms) is shorter than twice heartbeat_ms ({} ms); "
            "sending heartbeats every {} ms",
            Describe(*device_), h->watchdog_ms, settings_.heartbeat_ms, heartbeat_ns_ / kMs));
      }
      return;
    }
    const auto* t = std::get_if<p::Telemetry>(&f.message);
    if (!t || !reply_) return;  // telemetry of an earlier session
    last_rx_ns_ = now;
    device_magnet_on_ = t->magnet_on;
    device_ack_ = t->ack_seq;
    status_.device_rejected = t->rejected_frames;
    telemetry_.valid = true;
    telemetry_.received_ns = now;
    telemetry_.stage_p_xz_m = T_.ToTable({t->x_um * 1e-6, t->y_um * 1e-6});
    telemetry_.stage_v_xz_m_s = T_.VelocityToTable({t->vx_um_s * 1e-6, t->vy_um_s * 1e-6});
    telemetry_.magnet_on = t->magnet_on;
    telemetry_.faults = t->faults;
    telemetry_.device_state = t->state;
    telemetry_.device_time_ms = t->time_ms;
    telemetry_.firmware = t->firmware;
    telemetry_.acked_seq = t->ack_seq;

    if (status_.state == PropDriveState::kConnecting) {
      limiter_.Reset(telemetry_.stage_p_xz_m);
      status_.state = PropDriveState::kConnected;
      ++status_.connects;
      Log(fmt::format("connected to {}: firmware {}.{}.{}, watchdog {} ms", Describe(*device_),
                      t->firmware.major, t->firmware.minor, t->firmware.patch,
                      reply_->watchdog_ms));
      absent_said_ = false;
      last_note_.clear();
      magnet_sent_.reset();
      target_sent_.reset();
      next_command_ns_ = last_command_ns_ = now;
    } else if ((t->faults & p::kFaultWatchdog) || t->state == p::DeviceState::kIdle) {
      Log(fmt::format(
          "{}: the device ended the session ({}); starting a new one", Describe(*device_),
          (t->faults & p::kFaultWatchdog)
              ? fmt::format("its watchdog saw no host frame for {} ms", reply_->watchdog_ms)
              : std::string("it restarted")));
      ++status_.disconnects;
      status_.state = PropDriveState::kConnecting;
      hellos_ = 0;
      SendHello(now);
    }
  }

  // One setpoint through the limiter, and whatever frames it takes to get it to the device.
  void Command(StampNs now) {
    std::optional<CanTarget> want;
    StampNs set_ns = 0;
    {
      std::lock_guard lock(mailbox_.mu);
      want = mailbox_.target;
      set_ns = mailbox_.target_ns;
    }
    if (want) want->tracking_age_s += double(now - set_ns) * 1e-9;
    const LimitedCommand c = limiter_.Step(want, double(now - last_command_ns_) * 1e-9);
    last_command_ns_ = now;
    if (c.flags & kLimitClamped) ++status_.clamped_ticks;
    if (c.flags & kLimitInvalid) ++status_.invalid_ticks;
    if (c.flags & kLimitStale) ++status_.stale_ticks;
    telemetry_.command_p_xz_m = c.p_xz_m;
    telemetry_.command_v_xz_m_s = c.v_xz_m_s;
    telemetry_.command_magnet = c.magnet;
    telemetry_.command_flags = c.flags;

    // A frame may be lost on the way: resend what the device does not show it has.
    const bool magnet_due = now - magnet_ns_ > heartbeat_ns_;
    if (magnet_sent_ != c.magnet || (device_magnet_on_ != c.magnet && magnet_due)) {
      Queue(p::Magnet{c.magnet});
      magnet_sent_ = c.magnet;
      magnet_ns_ = now;
    }
    const glm::dvec2 ps = T_.ToStage(c.p_xz_m), vs = T_.VelocityToStage(c.v_xz_m_s);
    const p::SetTarget st{.x_um = Micro(ps.x),
                          .y_um = Micro(ps.y),
                          .vx_um_s = Micro(vs.x),
                          .vy_um_s = Micro(vs.y),
                          .speed_limit_um_s = StageLimit(settings_.speed_m_s, T_),
                          .accel_limit_um_s2 = StageLimit(settings_.servo_accel_m_s2, T_)};
    const bool acked = std::int32_t(device_ack_ - target_seq_) >= 0;
    if (target_sent_ != st || (!acked && now - target_ns_ > heartbeat_ns_)) {
      target_seq_ = Queue(st);
      target_sent_ = st;
      target_ns_ = now;
    }
    if (tx_len_ == 0 && now - last_tx_ns_ >= heartbeat_ns_) Queue(p::Heartbeat{});
    Flush(now);
  }

  std::uint32_t Queue(const p::Message& m) {
    assert(tx_len_ + p::kMaxFrameBytes <= tx_.size());
    tx_len_ += p::EncodeFrame(
        m, ++tx_seq_, std::span<std::uint8_t, p::kMaxFrameBytes>(&tx_[tx_len_], p::kMaxFrameBytes));
    ++tx_frames_;
    return tx_seq_;
  }

  void Flush(StampNs now) {
    if (tx_len_ == 0) return;
    const IoResult r =
        transport_.Write(std::span(tx_.data(), tx_len_), settings_.transfer_timeout_ms);
    const std::size_t frames = tx_frames_;
    tx_len_ = tx_frames_ = 0;
    switch (r.status) {
      case IoStatus::kOk:
        status_.frames_sent += frames;
        last_tx_ns_ = now;
        return;
      case IoStatus::kTimeout:
        ++status_.write_timeouts;
        return;
      case IoStatus::kNoDevice:
        return Lost(now, r.detail);
      case IoStatus::kError:
        return Restart(now, fmt::format("write failed ({})", r.detail));
    }
  }

  void Lost(StampNs now, const char* detail) {
    Log(fmt::format("lost {} ({}); visual-only until it returns", Describe(*device_), detail));
    Drop(now);
    absent_said_ = true;  // "lost" said it already
  }

  void Restart(StampNs now, const std::string& why) {
    Log(fmt::format("{}: {}; reconnecting", Describe(*device_), why));
    Drop(now);
  }

  // Back to searching, at once (a device that is still there is reopened on the next turn).
  void Drop(StampNs now) {
    transport_.Close();
    decoder_.EndOfStream();
    tx_len_ = tx_frames_ = 0;
    if (status_.state != PropDriveState::kNoDevice) ++status_.disconnects;
    status_.state = PropDriveState::kNoDevice;
    telemetry_.valid = false;
    device_.reset();
    reply_.reset();
    next_search_ns_ = now;
  }

  const PropDriveSettings& settings_;
  const StageTransform T_;
  PropTransport& transport_;
  const PropLog& log_;
  Mailbox& mailbox_;
  const bool own_thread_;
  SafetyLimiter limiter_;
  p::FrameDecoder decoder_{p::Receiver::kHost};
  PropDriveStatus status_;
  PropTelemetry telemetry_;
  std::vector<HotplugEvent> events_;
  std::array<std::uint8_t, 512> rx_{};
  std::array<std::uint8_t, 4 * p::kMaxFrameBytes> tx_{};
  std::size_t tx_len_ = 0, tx_frames_ = 0;
  std::uint32_t tx_seq_ = 0;

  std::optional<PropDeviceInfo> device_;
  std::optional<p::HelloReply> reply_;
  bool absent_said_ = false;
  std::string last_note_;
  StampNs next_search_ns_ = 0;
  int hellos_ = 0;
  StampNs hello_ns_ = 0;
  StampNs heartbeat_ns_;
  StampNs last_rx_ns_ = 0, last_tx_ns_ = 0;
  StampNs next_command_ns_ = 0, last_command_ns_ = 0;
  std::optional<bool> magnet_sent_;
  StampNs magnet_ns_ = 0;
  bool device_magnet_on_ = false;
  std::optional<p::SetTarget> target_sent_;
  std::uint32_t target_seq_ = 0;
  StampNs target_ns_ = 0;
  std::uint32_t device_ack_ = 0;
};

}  // namespace

const char* StateName(PropDriveState s) {
  switch (s) {
    case PropDriveState::kDisabled:
      return "disabled";
    case PropDriveState::kNoDevice:
      return "no device";
    case PropDriveState::kConnecting:
      return "connecting";
    case PropDriveState::kConnected:
      return "connected";
  }
  return "?";
}

PropLog StderrPropLog() {
  return [](std::string_view line) { fmt::print(stderr, "prop drive: {}\n", line); };
}

struct PropDrive::Impl {
  Impl(const PropDriveSettings& s, const Workspace& w, const StageTransform& T,
       std::unique_ptr<PropTransport> t, Threading threading, PropLog l)
      : settings(s),
        transport(std::move(t)),
        log(std::move(l)),
        own_thread(threading == Threading::kOwnThread) {
    if (transport) link.emplace(settings, w, T, *transport, log, mailbox, own_thread);
  }

  PropDriveSettings settings;
  std::unique_ptr<PropTransport> transport;
  PropLog log;
  bool own_thread;
  Mailbox mailbox;
  std::optional<Link> link;
  std::jthread thread;  // last: stopped and joined first
};

Result<std::unique_ptr<PropDrive>> PropDrive::Start(const PropDriveSettings& settings,
                                                    const Workspace& workspace,
                                                    const StageTransform& T_table_stage,
                                                    std::unique_ptr<PropTransport> transport,
                                                    Threading threading, PropLog log) {
  if (auto ok = T_table_stage.Check(); !ok) return std::unexpected(ok.error());
  if (!(workspace.min_xz_m.x < workspace.max_xz_m.x && workspace.min_xz_m.y < workspace.max_xz_m.y))
    return Fail("prop drive workspace", "is empty");
  if (settings.enabled && !transport) return Fail("prop drive", "enabled without a transport");
  auto impl = std::make_unique<Impl>(settings, workspace, T_table_stage,
                                     settings.enabled ? std::move(transport) : nullptr, threading,
                                     std::move(log));
  if (!settings.enabled) {
    impl->mailbox.status.state = PropDriveState::kDisabled;
    impl->log("disabled in prop_drive.toml ([device] enabled = false); running visual-only");
  } else if (impl->own_thread) {
    Impl* raw = impl.get();
    raw->thread = std::jthread([raw](std::stop_token stop) {
      while (!stop.stop_requested()) raw->link->Step(true);
      raw->link->Shutdown();
    });
  }
  return std::unique_ptr<PropDrive>(new PropDrive(std::move(impl)));
}

PropDrive::PropDrive(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

PropDrive::~PropDrive() {
  if (impl_->thread.joinable()) {
    impl_->thread.request_stop();
    impl_->thread.join();
  } else if (impl_->link) {
    impl_->link->Shutdown();
  }
}

void PropDrive::SetTarget(const CanTarget& target) {
  const StampNs now = impl_->own_thread ? SteadyNs() : 0;
  std::lock_guard lock(impl_->mailbox.mu);
  impl_->mailbox.target = target;
  impl_->mailbox.target_ns = impl_->own_thread ? now : impl_->mailbox.stepped_now_ns;
}

void PropDrive::ClearTarget() {
  std::lock_guard lock(impl_->mailbox.mu);
  impl_->mailbox.target.reset();
}

PropTelemetry PropDrive::LatestTelemetry() const {
  std::lock_guard lock(impl_->mailbox.mu);
  return impl_->mailbox.telemetry;
}

PropDriveStatus PropDrive::Status() const {
  std::lock_guard lock(impl_->mailbox.mu);
  return impl_->mailbox.status;
}

void PropDrive::Step(StampNs now_ns) {
  assert(!impl_->own_thread);
  if (!impl_->link) return;
  {
    std::lock_guard lock(impl_->mailbox.mu);
    impl_->mailbox.stepped_now_ns = now_ns;
  }
  impl_->link->Step(false);
}

}  // namespace kobito::propdrive
