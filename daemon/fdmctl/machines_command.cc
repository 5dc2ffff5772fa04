// fdmctl machines: the machines this host can reach. `--scan` lists the USB serial adapters
// attached (vendor and product ids, serial number, manufacturer, tty); `--serial SERIAL` prints
// the tty of one adapter, so a machine can be named by its adapter whatever tty it gets.
#include <fmt/format.h>

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "args.h"
#include "commands.h"
#include "fdm/common/json_writer.h"
#include "fdm/hwlink/usb_discovery.h"

namespace fdm::cli {
namespace {

const std::vector<FlagSpec> kFlags = {
    {"scan", false, "list the USB serial adapters attached to this host", ""},
    {"serial", true, "print the tty of the adapter with this serial number", "SERIAL"},
    {"json", false, "print one JSON document instead of text", ""},
};

constexpr const char* kHelp =
    "Usage: fdmctl machines --scan [--json]\n"
    "       fdmctl machines --serial SERIAL [--json]\n"
    "\n"
    "Lists the USB serial adapters a machine can be attached through: bus and port, vendor and\n"
    "product ids, manufacturer, product, serial number and tty. A machine configured as\n"
    "usb-serial:SERIAL is found through its adapter whatever tty the kernel gives it.\n"
    "With no USB devices (or no USB at all) the list is empty and the exit code 0.\n"
    "\n";

// "0403:6001".
std::string Ids(const hwlink::UsbSerialDevice& d) {
  return fmt::format("{:04x}:{:04x}", d.vendor_id, d.product_id);
}

std::string TtyList(const hwlink::UsbSerialDevice& d) {
  std::string s;
  for (const hwlink::UsbTty& t : d.ttys) s += (s.empty() ? "" : ",") + t.device;
  return s.empty() ? "-" : s;
}

void PrintText(const hwlink::UsbScan& scan) {
  std::printf("USB serial adapters: %zu\n", scan.devices.size());
  if (!scan.usb_available) std::printf("(USB is not available here: %s)\n", scan.note.c_str());
  if (scan.devices.empty()) return;
  std::printf("%-10s %-10s %-16s %-20s %-24s %s\n", "port", "id", "serial", "manufacturer",
              "product", "tty");
  for (const hwlink::UsbSerialDevice& d : scan.devices) {
    std::printf("%-10s %-10s %-16s %-20s %-24s %s\n", d.port_path.c_str(), Ids(d).c_str(),
                d.serial.empty() ? "-" : d.serial.c_str(),
                d.manufacturer.empty() ? "-" : d.manufacturer.c_str(),
                d.product.empty() ? "-" : d.product.c_str(), TtyList(d).c_str());
  }
}

void PrintJson(const hwlink::UsbScan& scan) {
  JsonWriter out;
  out.BeginObject();
  out.Member("usb_available", scan.usb_available).Member("hotplug", scan.hotplug_supported);
  if (!scan.note.empty()) out.Member("note", scan.note);
  out.Key("devices").BeginArray();
  for (const hwlink::UsbSerialDevice& d : scan.devices) {
    out.BeginObject();
    out.Member("port", d.port_path).Member("bus", static_cast<uint32_t>(d.bus));
    out.Member("address", static_cast<uint32_t>(d.address));
    out.Member("vendor_id", static_cast<uint32_t>(d.vendor_id));
    out.Member("product_id", static_cast<uint32_t>(d.product_id));
    out.Member("id", Ids(d)).Member("manufacturer", d.manufacturer);
    out.Member("product", d.product).Member("serial", d.serial);
    out.Key("ttys").BeginArray();
    for (const hwlink::UsbTty& t : d.ttys) {
      out.BeginObject().Member("device", t.device).Member("driver", t.driver).EndObject();
    }
    out.EndArray().EndObject();
  }
  out.EndArray().EndObject();
  std::printf("%s\n", out.str().c_str());
}

int FindSerial(const std::string& serial, bool json) {
  Result<std::string> tty = hwlink::FindTtyBySerial(serial);
  if (!tty) {
    std::fprintf(stderr, "fdmctl machines: %s\n", tty.error().message().c_str());
    return tty.error().code() == StatusCode::kNotFound ? kExitNoInput : kExitFailure;
  }
  if (json) {
    JsonWriter out;
    out.BeginObject().Member("serial", serial).Member("tty", *tty).EndObject();
    std::printf("%s\n", out.str().c_str());
  } else {
    std::printf("%s\n", tty->c_str());
  }
  return kExitOk;
}

}  // namespace

int RunMachines(const std::vector<std::string>& argv) {
  Args args;
  if (std::optional<int> exit = ParseOrExit("fdmctl machines", argv, kFlags, kHelp, args)) {
    return *exit;
  }
  if (!args.positional().empty()) {
    std::fprintf(stderr, "fdmctl machines: unexpected argument '%s'\n",
                 args.positional().front().c_str());
    return kExitUsage;
  }
  const bool json = args.Has("json");
  if (auto serial = args.Get("serial")) return FindSerial(*serial, json);
  if (!args.Has("scan")) {
    std::fprintf(stderr, "fdmctl machines: say --scan or --serial SERIAL (see --help)\n");
    return kExitUsage;
  }
  Result<hwlink::UsbScan> scan = hwlink::ScanUsbSerial();
  if (!scan) {
    std::fprintf(stderr, "fdmctl machines: %s\n", scan.error().message().c_str());
    return kExitFailure;
  }
  json ? PrintJson(*scan) : PrintText(*scan);
  return kExitOk;
}

}  // namespace fdm::cli
