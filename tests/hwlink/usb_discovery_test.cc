// USB discovery: the sysfs mapping on a fake tree, and a real scan that must succeed (with an
// empty list on machines without USB).
#include "fdm/hwlink/usb_discovery.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace fdm::hwlink {
namespace {

namespace fs = std::filesystem;

// A fake /sys with an FTDI adapter (ttyUSB0 under its interface), a CDC device (tty/ttyACM3)
// and a keyboard (no tty, not a serial vendor).
class FakeSysfs : public testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("hwlink_sysfs_" + std::to_string(getpid()));
    fs::remove_all(root_);
    const fs::path devs = root_ / "sys/bus/usb/devices";
    Device(devs / "1-1.2", "0403", "6001", "FTDI", "FT232R USB UART", "A10KZP45");
    fs::create_directories(devs / "1-1.2/1-1.2:1.0/ttyUSB0");
    fs::create_directories(root_ / "drivers/ftdi_sio");
    fs::create_directory_symlink(root_ / "drivers/ftdi_sio", devs / "1-1.2/1-1.2:1.0/driver");
    Device(devs / "2-3", "2e8a", "000a", "Maker", "Controller", "E66138");
    fs::create_directories(devs / "2-3/2-3:1.0/tty/ttyACM3");
    Device(devs / "1-4", "046d", "c31c", "Logitech", "Keyboard", "");
    fs::create_directories(devs / "1-4/1-4:1.0");
    fs::create_directories(devs / "usb1");
    options_.sysfs_root = (root_ / "sys").string();
    options_.dev_root = "/dev";
  }
  void TearDown() override { fs::remove_all(root_); }

  static void Attr(const fs::path& p, const std::string& v) { std::ofstream(p) << v << "\n"; }
  static void Device(const fs::path& d, const std::string& vid, const std::string& pid,
                     const std::string& mfr, const std::string& product,
                     const std::string& serial) {
    fs::create_directories(d);
    Attr(d / "idVendor", vid);
    Attr(d / "idProduct", pid);
    Attr(d / "manufacturer", mfr);
    Attr(d / "product", product);
    if (!serial.empty()) Attr(d / "serial", serial);
    Attr(d / "busnum", d.filename().string().substr(0, 1));
    Attr(d / "devnum", "7");
  }

  fs::path root_;
  DiscoveryOptions options_;
};

TEST_F(FakeSysfs, MapsInterfacesToTheirTtys) {
  std::vector<UsbTty> ttys = FindUsbTtys(options_, "1-1.2");
  ASSERT_EQ(ttys.size(), 1u);
  EXPECT_EQ(ttys[0].device, "/dev/ttyUSB0");
  EXPECT_EQ(ttys[0].driver, "ftdi_sio");
  std::vector<UsbTty> acm = FindUsbTtys(options_, "2-3");
  ASSERT_EQ(acm.size(), 1u);
  EXPECT_EQ(acm[0].device, "/dev/ttyACM3");
  EXPECT_TRUE(FindUsbTtys(options_, "1-4").empty());
  EXPECT_TRUE(FindUsbTtys(options_, "9-9").empty());
}

TEST_F(FakeSysfs, ListsSerialAdaptersOnly) {
  std::vector<UsbSerialDevice> list = ScanSysfsUsbSerial(options_);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].port_path, "1-1.2");
  EXPECT_EQ(list[0].vendor_id, 0x0403);
  EXPECT_EQ(list[0].product_id, 0x6001);
  EXPECT_EQ(list[0].manufacturer, "FTDI");
  EXPECT_EQ(list[0].serial, "A10KZP45");
  EXPECT_EQ(list[0].bus, 1);
  EXPECT_EQ(list[1].port_path, "2-3");
  EXPECT_EQ(list[1].ttys[0].device, "/dev/ttyACM3");
}

TEST_F(FakeSysfs, FindsAMachineByItsAdapterSerialNumber) {
  // With no real USB here, the lookup falls back to the sysfs tree.
  Result<std::string> tty = FindTtyBySerial("E66138", options_);
  if (!tty && tty.error().code() == StatusCode::kNotFound) {
    GTEST_SKIP() << "this host has real USB adapters; libusb's list is authoritative";
  }
  ASSERT_TRUE(tty) << tty.error().ToString();
  EXPECT_EQ(*tty, "/dev/ttyACM3");
  Result<std::string> spec = ResolveDevice("usb-serial:A10KZP45", options_);
  ASSERT_TRUE(spec);
  EXPECT_EQ(*spec, "/dev/ttyUSB0");
  Result<std::string> missing = FindTtyBySerial("NOPE", options_);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("A10KZP45"), std::string::npos)
      << missing.error().message();
}

TEST(UsbDiscovery, PathsPassThroughResolve) {
  Result<std::string> p = ResolveDevice("/dev/ttyUSB7");
  ASSERT_TRUE(p);
  EXPECT_EQ(*p, "/dev/ttyUSB7");
  EXPECT_FALSE(ResolveDevice(""));
}

TEST(UsbDiscovery, RealScanSucceedsEvenWithoutUsb) {
  Result<UsbScan> scan = ScanUsbSerial();
  ASSERT_TRUE(scan) << scan.error().ToString();
  for (const UsbSerialDevice& d : scan->devices) EXPECT_FALSE(d.port_path.empty());
  if (!scan->usb_available) {
    EXPECT_FALSE(scan->note.empty());
  }
}

TEST(UsbDiscovery, HotplugMonitorStartsWhereSupported) {
  auto monitor = UsbHotplugMonitor::Start([](UsbHotplugMonitor::Change, const UsbSerialDevice&) {});
  if (!monitor) {
    EXPECT_EQ(monitor.error().code(), StatusCode::kUnavailable);
    return;
  }
  monitor->reset();  // stops its thread promptly
}

}  // namespace
}  // namespace fdm::hwlink
