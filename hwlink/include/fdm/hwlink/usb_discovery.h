// Discovery of USB serial adapters: libusb lists the devices (vendor and product ids, serial
// number, manufacturer, product), sysfs maps each to its tty (/dev/ttyUSB0, /dev/ttyACM0), and
// libusb's hotplug callbacks report arrivals and departures where the platform supports them.
// A machine can be named "usb-serial:SERIAL" and is then found whatever tty it gets.
//
// Thread-safety: the free functions are thread-safe (each uses its own libusb context). A
// UsbHotplugMonitor calls its callback on its own thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"

namespace fdm::hwlink {

// One tty a USB interface provides.
struct UsbTty {
  std::string device;  // "/dev/ttyUSB0"
  std::string driver;  // "ftdi_sio", "cdc_acm", ... (empty when unknown)
};

struct UsbSerialDevice {
  uint8_t bus = 0;
  uint8_t address = 0;
  std::string port_path;  // the sysfs name, "1-1.2" (bus 1, hub port 1, port 2)
  uint16_t vendor_id = 0;
  uint16_t product_id = 0;
  std::string manufacturer;
  std::string product;
  std::string serial;
  std::vector<UsbTty> ttys;  // empty while the driver has not bound yet
};

struct UsbScan {
  bool usb_available = false;  // libusb initialised (false in containers without USB)
  bool hotplug_supported = false;
  std::string note;  // why USB is not available, when it is not
  std::vector<UsbSerialDevice> devices;
};

// Where sysfs and device nodes live (tests point these at a fake tree).
struct DiscoveryOptions {
  std::string sysfs_root = "/sys";
  std::string dev_root = "/dev";
};

// Lists the attached USB serial adapters: devices with a tty, a CDC interface or a known
// serial-chip vendor. No USB at all is not an error: an empty scan with a note.
Result<UsbScan> ScanUsbSerial(const DiscoveryOptions& options = {});

// The same list read from sysfs alone (sysfs_root/bus/usb/devices), without libusb.
std::vector<UsbSerialDevice> ScanSysfsUsbSerial(const DiscoveryOptions& options = {});

// The ttys of the USB device whose sysfs name is `port_path`, in interface order.
std::vector<UsbTty> FindUsbTtys(const DiscoveryOptions& options, const std::string& port_path);

// The tty of the adapter with serial number `serial`. NotFound names the serial and lists the
// serial numbers present; FailedPrecondition when it has no tty yet.
Result<std::string> FindTtyBySerial(std::string_view serial, const DiscoveryOptions& options = {});

// A device spec as SerialOptions::device takes it: "usb-serial:SERIAL" is looked up, anything
// else is a path and returned as it is.
Result<std::string> ResolveDevice(std::string_view spec, const DiscoveryOptions& options = {});

inline constexpr std::string_view kUsbSerialPrefix = "usb-serial:";

// Reports USB devices arriving and leaving, on a thread of its own.
class UsbHotplugMonitor {
 public:
  enum class Change { kArrived, kLeft };
  // Called on the monitor's thread. On arrival the ttys may still be empty (the kernel binds
  // the driver a moment later); on departure only ids, bus and port are known.
  using Callback = std::function<void(Change, const UsbSerialDevice&)>;

  // Unavailable when libusb cannot start or the platform has no hotplug support.
  static Result<std::unique_ptr<UsbHotplugMonitor>> Start(Callback callback,
                                                          const DiscoveryOptions& options = {});
  ~UsbHotplugMonitor();
  UsbHotplugMonitor(const UsbHotplugMonitor&) = delete;
  UsbHotplugMonitor& operator=(const UsbHotplugMonitor&) = delete;

 private:
  struct Impl;  // libusb state; defined in usb_discovery.cc only
  explicit UsbHotplugMonitor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm::hwlink
