#pragma once
// Watches for a USB device (the serial adapter) leaving and arriving, through
// libusb hot-plug notification, on its own event thread.
//
// Thread safety: the counters are atomics, readable from any thread.
#include <atomic>
#include <cstdint>
#include <thread>

struct libusb_context;

namespace persuade::tracker::detail {

class UsbHotplugWatch {
 public:
  /// Starts watching vendor:product. active() is false when libusb or its
  /// hot-plug support is unavailable (the driver then relies on reopening
  /// the port path alone).
  UsbHotplugWatch(int vendor_id, int product_id);
  ~UsbHotplugWatch();
  UsbHotplugWatch(const UsbHotplugWatch&) = delete;
  UsbHotplugWatch& operator=(const UsbHotplugWatch&) = delete;

  bool active() const { return active_; }
  /// Incremented on every arrival / departure of a matching device.
  std::uint64_t arrivals() const { return arrivals_.load(std::memory_order_acquire); }
  std::uint64_t departures() const { return departures_.load(std::memory_order_acquire); }

  /// Called by libusb's callback (public for the C trampoline).
  void on_event(bool arrived);

 private:
  libusb_context* ctx_ = nullptr;
  int handle_ = 0;
  bool active_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> arrivals_{0};
  std::atomic<std::uint64_t> departures_{0};
  std::thread events_;
};

}  // namespace persuade::tracker::detail
