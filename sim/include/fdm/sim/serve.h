// Server: `fdm-sim serve` as a library. It makes a pty (PtyDevice), runs a ServeEndpoint (the
// real MachineSession and the simulated Machine) on its master through hwlink's SerialTransport,
// the transport a host uses, and optionally a control socket (ControlSocket) whose requests
// inject faults and ask for reports. A disconnect fault closes the master through the transport
// and brings a new pty back behind the same symlink after the fault's duration.
//
// Guarantees: after Stop() (or the destructor) the I/O and control threads have ended and the
// symlink and the socket file are gone; FinalReport() is the report as of Stop().
//
// Thread-safety: every member may be called from any thread except the executed hook's (which
// runs on the I/O thread).
#pragma once

#include <memory>
#include <string>

#include "fdm/common/result.h"
#include "fdm/sim/build_report.h"
#include "fdm/sim/link_settings.h"
#include "fdm/sim/machine_model.h"
#include "fdm/sim/serve_endpoint.h"

namespace fdm::hwlink {
class SerialTransport;
}

namespace fdm::sim {

class ControlSocket;
class PtyDevice;

struct ServeOptions {
  LinkSettings link;
  MachineModel model = MachineModel::Fdm1600();
  std::string link_path;     // a symlink to the pty, or "" for none
  std::string control_path;  // the control socket, or "" for none
};

class Server {
 public:
  // Errors: those of PtyDevice::Create and ControlSocket::Start; nothing is left behind.
  static Result<std::unique_ptr<Server>> Start(const ServeOptions& options,
                                               ServeEndpoint::ExecutedHook hook = {});
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // The path a host opens (the symlink, else the pty's slave), and the slave itself.
  std::string host_path() const;
  std::string slave_path() const;

  // Answers one control request (a JSON object, docs/SIMULATOR.md) with one JSON line: what
  // the control socket does with each line it reads.
  std::string Control(std::string_view request);
  // The report now. Unavailable once stopped (use FinalReport).
  Result<BuildReport> Report();

  // Stops serving: control socket, then the transport; removes the symlink. Idempotent.
  void Stop();
  // REQUIRES: Stop() was called.
  BuildReport FinalReport();

 private:
  Server() = default;
  // Runs `fn` on the I/O thread and waits for it (at most 5 s: Unavailable).
  Status OnIoThread(const std::function<void()>& fn);

  ServeOptions options_;
  std::unique_ptr<PtyDevice> pty_;
  std::unique_ptr<ServeEndpoint> endpoint_;
  std::unique_ptr<hwlink::SerialTransport> transport_;
  std::unique_ptr<ControlSocket> control_;
  std::mutex stop_mu_;
  bool stopped_ = false;
};

}  // namespace fdm::sim
