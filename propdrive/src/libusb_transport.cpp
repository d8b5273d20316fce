// PropTransport over libusb-1.0: synchronous bulk transfers with timeouts on the driver's thread,
// hotplug callbacks where libusb has them (Linux with udev or netlink).
#include "kobito/propdrive/libusb_transport.hpp"

#include <fmt/format.h>
#include <libusb.h>

#include <algorithm>
#include <array>
#include <optional>

namespace kobito::propdrive {
namespace {

std::string PortOf(libusb_device* dev) {
  std::array<std::uint8_t, 8> ports{};
  const int n = libusb_get_port_numbers(dev, ports.data(), int(ports.size()));
  std::string s = fmt::format("usb {}", libusb_get_bus_number(dev));
  for (int i = 0; i < n; ++i) s += fmt::format("{}{}", i == 0 ? '-' : '.', ports[size_t(i)]);
  return s;
}

std::string OpenHint(int err) {
  switch (err) {
    case LIBUSB_ERROR_ACCESS:
      return "no permission: install the udev rule of docs/prop-drive.md and replug the device";
    case LIBUSB_ERROR_BUSY:
      return "another program has claimed the device";
    default:
      return libusb_strerror(err);
  }
}

IoResult Map(int err, int transferred) {
  const std::size_t n = std::size_t(std::max(transferred, 0));
  switch (err) {
    case LIBUSB_SUCCESS:
      return {IoStatus::kOk, n};
    case LIBUSB_ERROR_TIMEOUT:
      return {n > 0 ? IoStatus::kOk : IoStatus::kTimeout, n, "LIBUSB_ERROR_TIMEOUT"};
    case LIBUSB_ERROR_NO_DEVICE:
      return {IoStatus::kNoDevice, n, "LIBUSB_ERROR_NO_DEVICE"};
    default:
      return {IoStatus::kError, n, libusb_error_name(err)};
  }
}

class LibusbTransport final : public PropTransport {
 public:
  explicit LibusbTransport(libusb_context* ctx) : ctx_(ctx) {
    if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
      const int r = libusb_hotplug_register_callback(
          ctx_,
          libusb_hotplug_event(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED |
                               LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
          LIBUSB_HOTPLUG_NO_FLAGS, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
          LIBUSB_HOTPLUG_MATCH_ANY, &LibusbTransport::OnHotplug, this, &hotplug_);
      hotplug_on_ = r == LIBUSB_SUCCESS;
    }
  }
  ~LibusbTransport() override {
    Close();
    if (hotplug_on_) libusb_hotplug_deregister_callback(ctx_, hotplug_);
    libusb_exit(ctx_);
  }

  Result<std::vector<PropDeviceInfo>> Enumerate(const PropDeviceMatch& match) override {
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx_, &list);
    if (n < 0)
      return Fail("libusb", fmt::format("cannot list USB devices: {}", libusb_error_name(int(n))));
    std::vector<PropDeviceInfo> found;
    for (ssize_t i = 0; i < n; ++i) {
      libusb_device_descriptor desc{};
      if (libusb_get_device_descriptor(list[i], &desc) != 0) continue;
      if (desc.idVendor != match.vid || desc.idProduct != match.pid) continue;
      PropDeviceInfo info{desc.idVendor, desc.idProduct, "", PortOf(list[i])};
      // The serial needs the device opened; without permission it stays unknown and Open()
      // reports the permission problem, which says more than "not found".
      libusb_device_handle* h = nullptr;
      if (desc.iSerialNumber != 0 && libusb_open(list[i], &h) == 0) {
        std::array<unsigned char, 128> s{};
        const int len =
            libusb_get_string_descriptor_ascii(h, desc.iSerialNumber, s.data(), int(s.size()));
        if (len > 0) info.serial.assign(reinterpret_cast<const char*>(s.data()), size_t(len));
        libusb_close(h);
      }
      if (!match.serial.empty() && !info.serial.empty() && info.serial != match.serial) continue;
      found.push_back(std::move(info));
    }
    libusb_free_device_list(list, 1);
    std::ranges::sort(found, {}, &PropDeviceInfo::port);
    return found;
  }

  Result<void> Open(const PropDeviceInfo& device) override {
    Close();
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx_, &list);
    libusb_device* dev = nullptr;
    for (ssize_t i = 0; i < n; ++i) {
      libusb_device_descriptor desc{};
      if (libusb_get_device_descriptor(list[i], &desc) == 0 && desc.idVendor == device.vid &&
          desc.idProduct == device.pid && PortOf(list[i]) == device.port)
        dev = libusb_ref_device(list[i]);
    }
    if (n >= 0) libusb_free_device_list(list, 1);
    if (!dev) return Fail(Describe(device), "cannot open: it is no longer plugged in");
    auto opened = OpenDevice(dev, device);
    libusb_unref_device(dev);
    return opened;
  }

  void Close() override {
    if (!handle_) return;
    libusb_release_interface(handle_, interface_);
    libusb_close(handle_);
    handle_ = nullptr;
  }

  bool is_open() const override { return handle_ != nullptr; }

  IoResult Write(std::span<const std::uint8_t> bytes, int timeout_ms) override {
    if (!handle_) return {IoStatus::kNoDevice, 0, "not open"};
    int transferred = 0;
    // libusb takes a non-const buffer for both directions; OUT transfers only read it.
    const int r =
        libusb_bulk_transfer(handle_, ep_out_, const_cast<std::uint8_t*>(bytes.data()),
                             int(bytes.size()), &transferred, unsigned(std::max(timeout_ms, 1)));
    if (r == LIBUSB_ERROR_PIPE) libusb_clear_halt(handle_, ep_out_);
    return Map(r, transferred);
  }

  IoResult Read(std::span<std::uint8_t> buffer, int timeout_ms) override {
    if (!handle_) return {IoStatus::kNoDevice, 0, "not open"};
    int transferred = 0;
    const int r = libusb_bulk_transfer(handle_, ep_in_, buffer.data(), int(buffer.size()),
                                       &transferred, unsigned(std::max(timeout_ms, 1)));
    if (r == LIBUSB_ERROR_PIPE) libusb_clear_halt(handle_, ep_in_);
    return Map(r, transferred);
  }

  bool has_hotplug() const override { return hotplug_on_; }

  void PollEvents(int timeout_ms, std::vector<HotplugEvent>& out) override {
    timeval tv{timeout_ms / 1000, (timeout_ms % 1000) * 1000};
    libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
    out.insert(out.end(), events_.begin(), events_.end());
    events_.clear();
  }

 private:
  // Called from within libusb's event handling on the driver's thread.
  static int LIBUSB_CALL OnHotplug(libusb_context*, libusb_device* dev, libusb_hotplug_event ev,
                                   void* self) {
    libusb_device_descriptor desc{};
    libusb_get_device_descriptor(dev, &desc);
    static_cast<LibusbTransport*>(self)->events_.push_back(
        {ev == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED ? HotplugEvent::Kind::kArrived
                                                   : HotplugEvent::Kind::kLeft,
         desc.idVendor, desc.idProduct, PortOf(dev)});
    return 0;  // stay registered
  }

  Result<void> OpenDevice(libusb_device* dev, const PropDeviceInfo& device) {
    const std::string where = Describe(device);
    libusb_device_handle* h = nullptr;
    if (int r = libusb_open(dev, &h); r != 0)
      return Fail(where, fmt::format("cannot open: {} ({})", libusb_error_name(r), OpenHint(r)));
    auto fail = [&](std::string what) {
      libusb_close(h);
      return Fail(where, std::move(what));
    };
    libusb_set_auto_detach_kernel_driver(h, 1);  // not supported everywhere: then nothing to do
    libusb_config_descriptor* config = nullptr;
    if (int r = libusb_get_active_config_descriptor(dev, &config); r != 0)
      return fail(fmt::format("cannot read its configuration: {}", libusb_error_name(r)));
    // The first vendor-class interface with a bulk IN and a bulk OUT endpoint.
    std::optional<int> iface;
    std::uint8_t in = 0, out = 0;
    for (int i = 0; i < config->bNumInterfaces && !iface; ++i) {
      if (config->interface[i].num_altsetting < 1) continue;
      const libusb_interface_descriptor& alt = config->interface[i].altsetting[0];
      if (alt.bInterfaceClass != LIBUSB_CLASS_VENDOR_SPEC) continue;
      std::uint8_t ep_in = 0, ep_out = 0;
      for (int e = 0; e < alt.bNumEndpoints; ++e) {
        const libusb_endpoint_descriptor& ep = alt.endpoint[e];
        if ((ep.bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) != LIBUSB_TRANSFER_TYPE_BULK) continue;
        ((ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) ? ep_in : ep_out) = ep.bEndpointAddress;
      }
      if (ep_in != 0 && ep_out != 0) {
        iface = alt.bInterfaceNumber;
        in = ep_in;
        out = ep_out;
      }
    }
    libusb_free_config_descriptor(config);
    if (!iface)
      return fail(
          "has no vendor-class interface with a bulk IN and a bulk OUT endpoint "
          "(docs/prop-drive-protocol.md, \"USB\")");
    if (int r = libusb_claim_interface(h, *iface); r != 0)
      return fail(fmt::format("cannot claim interface {}: {} ({})", *iface, libusb_error_name(r),
                              OpenHint(r)));
    handle_ = h;
    interface_ = *iface;
    ep_in_ = in;
    ep_out_ = out;
    return {};
  }

  libusb_context* ctx_;
  libusb_hotplug_callback_handle hotplug_{};
  bool hotplug_on_ = false;
  std::vector<HotplugEvent> events_;
  libusb_device_handle* handle_ = nullptr;
  int interface_ = 0;
  std::uint8_t ep_in_ = 0, ep_out_ = 0;
};

}  // namespace

Result<std::unique_ptr<PropTransport>> OpenLibusbTransport() {
  libusb_context* ctx = nullptr;
  if (int r = libusb_init(&ctx); r != 0)
    return Fail("libusb", fmt::format("cannot start: {}", libusb_error_name(r)));
  return std::unique_ptr<PropTransport>(std::make_unique<LibusbTransport>(ctx));
}

}  // namespace kobito::propdrive
