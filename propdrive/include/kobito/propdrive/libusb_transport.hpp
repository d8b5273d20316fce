// The real prop-drive transport: libusb-1.0, bulk endpoints of a vendor-class interface. libusb
// itself stays inside libusb_transport.cpp.
#pragma once

#include <memory>

#include "kobito/config/error.hpp"
#include "kobito/propdrive/transport.hpp"

namespace kobito::propdrive {

// libusb-1.0 with one context of its own; hotplug when libusb has the capability. Fails when
// libusb cannot start (no USB stack); then the installation can only run visual-only.
Result<std::unique_ptr<PropTransport>> OpenLibusbTransport();

}  // namespace kobito::propdrive
