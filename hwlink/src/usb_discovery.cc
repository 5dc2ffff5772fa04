#include "fdm/hwlink/usb_discovery.h"

#include <libusb.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

namespace fdm::hwlink {
namespace {

namespace fs = std::filesystem;

// Vendors whose devices are serial bridges: FTDI, Prolific, WCH (CH340), Silicon Labs (CP210x).
constexpr uint16_t kSerialVendors[] = {0x0403, 0x067b, 0x1a86, 0x10c4};
constexpr uint8_t kClassCdc = 0x02;

// The first line of a sysfs attribute file, or "" when it cannot be read.
std::string ReadAttribute(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  if (in) std::getline(in, line);
  return line;
}

// A hex attribute ("0403"); 0 when missing or not hex.
uint16_t ParseHex16(const std::string& s) {
  char* end = nullptr;
  const unsigned long v = std::strtoul(s.c_str(), &end, 16);
  return end != s.c_str() && v <= 0xFFFF ? static_cast<uint16_t>(v) : 0;
}

// tty names directly in an interface directory (usb-serial drivers) or in its tty/ (cdc_acm).
std::vector<std::string> TtyNamesIn(const fs::path& iface) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const fs::path& dir : {iface, iface / "tty"}) {
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("tty", 0) == 0 && n.size() > 3 && n != "tty") names.push_back(n);
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The bound driver's name (the link target of iface/driver).
std::string DriverOf(const fs::path& iface) {
  std::error_code ec;
  fs::path target = fs::read_symlink(iface / "driver", ec);
  return ec ? std::string() : target.filename().string();
}

bool IsSerialVendor(uint16_t vid) {
  return std::find(std::begin(kSerialVendors), std::end(kSerialVendors), vid) !=
         std::end(kSerialVendors);
}

// The sysfs name of a libusb device: "bus-port.port...", or "" for root hubs.
std::string PortPath(libusb_device* dev) {
  uint8_t ports[8];
  const int n = libusb_get_port_numbers(dev, ports, sizeof ports);
  if (n <= 0) return {};
  std::string s = std::to_string(libusb_get_bus_number(dev)) + "-";
  for (int i = 0; i < n; ++i) s += (i ? "." : "") + std::to_string(ports[i]);
  return s;
}

// A string descriptor through libusb, or "" (no permission, no descriptor).
std::string UsbString(libusb_device_handle* h, uint8_t index) {
  if (!h || index == 0) return {};
  unsigned char buf[256];
  const int n = libusb_get_string_descriptor_ascii(h, index, buf, sizeof buf);
  return n > 0 ? std::string(reinterpret_cast<char*>(buf), static_cast<size_t>(n)) : std::string();
}

// True when any interface of the active configuration is CDC (class 2 or 10).
bool HasCdcInterface(libusb_device* dev) {
  libusb_config_descriptor* cfg = nullptr;
  if (libusb_get_active_config_descriptor(dev, &cfg) != 0 || !cfg) return false;
  bool cdc = false;
  for (int i = 0; i < cfg->bNumInterfaces; ++i) {
    for (int a = 0; a < cfg->interface[i].num_altsetting; ++a) {
      const uint8_t c = cfg->interface[i].altsetting[a].bInterfaceClass;
      cdc = cdc || c == kClassCdc || c == LIBUSB_CLASS_DATA;
    }
  }
  libusb_free_config_descriptor(cfg);
  return cdc;
}

// Ids, bus and port of a libusb device, its strings (libusb, else sysfs) and its ttys.
UsbSerialDevice Describe(libusb_device* dev, const DiscoveryOptions& options, bool strings) {
  UsbSerialDevice d;
  libusb_device_descriptor desc{};
  (void)libusb_get_device_descriptor(dev, &desc);
  d.bus = libusb_get_bus_number(dev);
  d.address = libusb_get_device_address(dev);
  d.port_path = PortPath(dev);
  d.vendor_id = desc.idVendor;
  d.product_id = desc.idProduct;
  if (strings) {
    libusb_device_handle* h = nullptr;
    if (libusb_open(dev, &h) == 0) {
      d.manufacturer = UsbString(h, desc.iManufacturer);
      d.product = UsbString(h, desc.iProduct);
      d.serial = UsbString(h, desc.iSerialNumber);
      libusb_close(h);
    }
    const fs::path sys = fs::path(options.sysfs_root) / "bus/usb/devices" / d.port_path;
    if (d.manufacturer.empty()) d.manufacturer = ReadAttribute(sys / "manufacturer");
    if (d.product.empty()) d.product = ReadAttribute(sys / "product");
    if (d.serial.empty()) d.serial = ReadAttribute(sys / "serial");
  }
  if (!d.port_path.empty()) d.ttys = FindUsbTtys(options, d.port_path);
  return d;
}

}  // namespace

std::vector<UsbTty> FindUsbTtys(const DiscoveryOptions& options, const std::string& port_path) {
  std::vector<UsbTty> ttys;
  const fs::path dev = fs::path(options.sysfs_root) / "bus/usb/devices" / port_path;
  std::vector<fs::path> ifaces;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dev, ec)) {
    // Interfaces are named "<port_path>:<config>.<interface>".
    if (e.path().filename().string().rfind(port_path + ":", 0) == 0) ifaces.push_back(e.path());
  }
  std::sort(ifaces.begin(), ifaces.end());
  for (const fs::path& iface : ifaces) {
    for (const std::string& name : TtyNamesIn(iface)) {
      ttys.push_back({(fs::path(options.dev_root) / name).string(), DriverOf(iface)});
    }
  }
  return ttys;
}

std::vector<UsbSerialDevice> ScanSysfsUsbSerial(const DiscoveryOptions& options) {
  std::vector<UsbSerialDevice> out;
  std::error_code ec;
  const fs::path root = fs::path(options.sysfs_root) / "bus/usb/devices";
  std::vector<fs::path> devices;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const std::string n = e.path().filename().string();
    // Devices, not interfaces ("1-1.2:1.0") nor root hubs ("usb1").
    if (n.find(':') == std::string::npos && n.find('-') != std::string::npos) {
      devices.push_back(e.path());
    }
  }
  std::sort(devices.begin(), devices.end());
  for (const fs::path& p : devices) {
    UsbSerialDevice d;
    d.port_path = p.filename().string();
    d.bus = static_cast<uint8_t>(std::atoi(ReadAttribute(p / "busnum").c_str()));
    d.address = static_cast<uint8_t>(std::atoi(ReadAttribute(p / "devnum").c_str()));
    d.vendor_id = ParseHex16(ReadAttribute(p / "idVendor"));
    d.product_id = ParseHex16(ReadAttribute(p / "idProduct"));
    d.manufacturer = ReadAttribute(p / "manufacturer");
    d.product = ReadAttribute(p / "product");
    d.serial = ReadAttribute(p / "serial");
    d.ttys = FindUsbTtys(options, d.port_path);
    if (!d.ttys.empty() || IsSerialVendor(d.vendor_id)) out.push_back(std::move(d));
  }
  return out;
}

Result<UsbScan> ScanUsbSerial(const DiscoveryOptions& options) {
  UsbScan scan;
  libusb_context* ctx = nullptr;
  if (int rc = libusb_init(&ctx); rc != 0) {
    scan.note = std::string("libusb cannot start: ") + libusb_error_name(rc);
    scan.devices = ScanSysfsUsbSerial(options);
    return scan;
  }
  scan.usb_available = true;
  scan.hotplug_supported = libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) != 0;
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  if (n < 0) {
    libusb_exit(ctx);
    return Status::IoError(std::string("listing USB devices: ") +
                           libusb_error_name(static_cast<int>(n)));
  }
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(list[i], &desc) != 0 || PortPath(list[i]).empty()) continue;
    UsbSerialDevice d = Describe(list[i], options, /*strings=*/true);
    if (!d.ttys.empty() || IsSerialVendor(d.vendor_id) || HasCdcInterface(list[i])) {
      scan.devices.push_back(std::move(d));
    }
  }
  libusb_free_device_list(list, 1);
  libusb_exit(ctx);
  std::sort(
      scan.devices.begin(), scan.devices.end(),
      [](const UsbSerialDevice& a, const UsbSerialDevice& b) { return a.port_path < b.port_path; });
  return scan;
}

Result<std::string> FindTtyBySerial(std::string_view serial, const DiscoveryOptions& options) {
  FDM_ASSIGN_OR_RETURN(UsbScan scan, ScanUsbSerial(options));
  std::vector<UsbSerialDevice> devices = std::move(scan.devices);
  if (devices.empty()) devices = ScanSysfsUsbSerial(options);
  std::string present;
  for (const UsbSerialDevice& d : devices) {
    if (d.serial == serial) {
      if (d.ttys.empty()) {
        return Status::FailedPrecondition("the USB adapter with serial number '" +
                                          std::string(serial) + "' has no tty (yet)");
      }
      return d.ttys.front().device;
    }
    if (!d.serial.empty()) present += (present.empty() ? "" : ", ") + d.serial;
  }
  return Status::NotFound(
      "no USB serial adapter with serial number '" + std::string(serial) + "' is attached" +
      (present.empty() ? std::string(" (none is)") : " (present: " + present + ")"));
}

Result<std::string> ResolveDevice(std::string_view spec, const DiscoveryOptions& options) {
  if (spec.rfind(kUsbSerialPrefix, 0) == 0) {
    return FindTtyBySerial(spec.substr(kUsbSerialPrefix.size()), options);
  }
  if (spec.empty()) return Status::InvalidArgument("no serial device given");
  return std::string(spec);
}

struct UsbHotplugMonitor::Impl {
  Callback callback;
  DiscoveryOptions options;
  libusb_context* ctx = nullptr;
  libusb_hotplug_callback_handle handle = 0;
  std::atomic<bool> running{true};
  std::thread thread;

  // libusb's C callback: forwards to `callback`. Returns 0 to stay registered.
  static int LIBUSB_CALL OnEvent(libusb_context*, libusb_device* dev, libusb_hotplug_event ev,
                                 void* user) {
    auto* self = static_cast<Impl*>(user);
    const bool arrived = ev == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED;
    // No synchronous USB I/O inside a hotplug callback (libusb's rule): strings come from sysfs.
    UsbSerialDevice d = Describe(dev, self->options, /*strings=*/false);
    if (arrived && !d.port_path.empty()) {
      const fs::path sys = fs::path(self->options.sysfs_root) / "bus/usb/devices" / d.port_path;
      d.manufacturer = ReadAttribute(sys / "manufacturer");
      d.product = ReadAttribute(sys / "product");
      d.serial = ReadAttribute(sys / "serial");
    }
    self->callback(arrived ? Change::kArrived : Change::kLeft, d);
    return 0;
  }

  // The event loop of the monitor's thread; wakes every 100 ms to notice Stop.
  void Run() {
    while (running.load()) {
      timeval tv{0, 100000};
      libusb_handle_events_timeout_completed(ctx, &tv, nullptr);
    }
  }
};

UsbHotplugMonitor::UsbHotplugMonitor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<UsbHotplugMonitor>> UsbHotplugMonitor::Start(
    Callback callback, const DiscoveryOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->callback = std::move(callback);
  impl->options = options;
  if (int rc = libusb_init(&impl->ctx); rc != 0) {
    return Status::Unavailable(std::string("libusb cannot start: ") + libusb_error_name(rc));
  }
  if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
    libusb_exit(impl->ctx);
    return Status::Unavailable("this platform has no USB hotplug support");
  }
  const int events = LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT;
  if (int rc = libusb_hotplug_register_callback(
          impl->ctx, static_cast<libusb_hotplug_event>(events), LIBUSB_HOTPLUG_NO_FLAGS,
          LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
          &Impl::OnEvent, impl.get(), &impl->handle);
      rc != 0) {
    libusb_exit(impl->ctx);
    return Status::Unavailable(std::string("USB hotplug registration failed: ") +
                               libusb_error_name(rc));
  }
  Impl* raw = impl.get();
  raw->thread = std::thread([raw] { raw->Run(); });
  return std::unique_ptr<UsbHotplugMonitor>(new UsbHotplugMonitor(std::move(impl)));
}

UsbHotplugMonitor::~UsbHotplugMonitor() {
  impl_->running = false;
  // Deregistering wakes the event loop, so the thread notices `running` at once.
  libusb_hotplug_deregister_callback(impl_->ctx, impl_->handle);
  if (impl_->thread.joinable()) impl_->thread.join();
  libusb_exit(impl_->ctx);
}

}  // namespace fdm::hwlink
