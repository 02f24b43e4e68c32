#include "usb_watch.hpp"

#include <libusb-1.0/libusb.h>

namespace persuade::tracker::detail {
namespace {

int LIBUSB_CALL hotplug_trampoline(libusb_context*, libusb_device*, libusb_hotplug_event event,
                                   void* user_data) {
  static_cast<UsbHotplugWatch*>(user_data)->on_event(event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED);
  return 0;  // stay registered
}

}  // namespace

UsbHotplugWatch::UsbHotplugWatch(int vendor_id, int product_id) {
  if (libusb_init(&ctx_) != 0) {
    ctx_ = nullptr;
    return;
  }
  if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) == 0) return;
  const auto events = static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED |
                                                        LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT);
  if (libusb_hotplug_register_callback(ctx_, events, LIBUSB_HOTPLUG_NO_FLAGS, vendor_id, product_id,
                                       LIBUSB_HOTPLUG_MATCH_ANY, hotplug_trampoline, this,
                                       &handle_) != LIBUSB_SUCCESS) {
    return;
  }
  active_ = true;
  events_ = std::thread([this] {
    while (!stop_.load(std::memory_order_acquire)) {
      timeval tv{0, 100'000};
      libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
    }
  });
}

UsbHotplugWatch::~UsbHotplugWatch() {
  stop_.store(true, std::memory_order_release);
  if (active_) libusb_hotplug_deregister_callback(ctx_, handle_);  // wakes the event loop
  if (events_.joinable()) events_.join();
  if (ctx_ != nullptr) libusb_exit(ctx_);
}

void UsbHotplugWatch::on_event(bool arrived) {
  (arrived ? arrivals_ : departures_).fetch_add(1, std::memory_order_acq_rel);
}

}  // namespace persuade::tracker::detail
