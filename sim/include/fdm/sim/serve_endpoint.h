// ServeEndpoint: the simulated machine as the link sees it. A LinkEndpoint (so the project's
// SerialTransport carries it, as it carries the host) made of the real MachineSession, the
// simulated Machine that executes the session's queue, the line's pacing and its faults:
//
// - Pacing: a pty moves bytes at once, so bytes read reach the session only when they would
//   have arrived at the configured baud rate (10 bits a byte), and bytes the session sends are
//   written when they would have left a UART at that rate (hwlink::VirtualWire both ways).
// - Execution: while the session can execute, Front() goes to Machine::Execute; the simulated
//   time it took passes (divided by the speed; at once at --speed max), then PopExecuted. A
//   fault from Execute goes to RaiseFault; an empty queue while building is an underrun
//   (Machine::Idle(seconds, true)); temperatures go to SetTemperatures.
// - Faults (link_settings.h): noise on the line, a disconnect (through the unplug handler,
//   which closes the pty), mute, stall, power loss (a fresh session at index 0, the Machine's
//   PowerLoss keeping only the deposit), filament run-out and heater failures.
//
// Guarantees: a command is handed to the executed hook, and counted, once per PopExecuted, in
// index order; a command cut short by a power loss or discarded by an abort is not counted.
//
// Thread-safety: none. Everything runs on the transport's I/O thread (reach it through
// SerialTransport::Post).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fdm/hwlink/machine_session.h"
#include "fdm/hwlink/virtual_wire.h"
#include "fdm/sim/build_report.h"
#include "fdm/sim/link_noise.h"
#include "fdm/sim/link_settings.h"
#include "fdm/sim/machine.h"

namespace fdm::sim {

class ServeEndpoint final : public hwlink::LinkEndpoint {
 public:
  using TimePoint = hwlink::TimePoint;
  using Duration = hwlink::Duration;
  // Called after each command completed, with its absolute index (before PopExecuted).
  using ExecutedHook = std::function<void(uint64_t index, const hwlink::Command& command)>;
  // Called when a disconnect fault strikes: close the line now, let it return after `lasts`.
  using UnplugHandler = std::function<void(Duration lasts)>;

  // REQUIRES: settings and model valid (ApplyLinkJson, Validate). `start` is when serving began
  // (the origin of FaultSpec::at_s).
  ServeEndpoint(const LinkSettings& settings, const MachineModel& model, TimePoint start);
  ~ServeEndpoint() override;

  void OnBytes(std::span<const uint8_t> bytes, TimePoint now) override;
  void OnTimer(TimePoint now) override;
  void TakeOutbox(TimePoint now, std::vector<uint8_t>& out) override;
  TimePoint NextDeadline() const override;
  void OnTransportUp(TimePoint now) override;
  void OnTransportDown(TimePoint now) override;
  std::string DumpDiagnostics(TimePoint now) const override;

  void SetExecutedHook(ExecutedHook hook) { executed_hook_ = std::move(hook); }
  void SetUnplugHandler(UnplugHandler handler) { unplug_ = std::move(handler); }

  // A fault now (its at_s / after_bytes are ignored). FailedPrecondition for a disconnect
  // without an unplug handler.
  Status Inject(const FaultSpec& fault, TimePoint now);
  void SetNoise(const LineNoise& noise);
  // Ends a mute or stall early, or both.
  void ClearMute() { mute_until_.reset(); }
  void ClearStall() { stall_until_.reset(); }
  // A new spool: the filament no longer runs out (after a filament-out fault; the host's
  // RESUME then carries on).
  void Refill();
  // The failed heaters repaired: they heat again (the host's RESUME then carries on).
  void RepairHeaters() { machine_->RepairHeaters(); }
  // The operator took the part off: a plate sensor reports the plate clear. FailedPrecondition
  // without a plate sensor, or while the machine executes its queue (a build that was aborted
  // or never reached its END has stopped, so its part can come off).
  Status ClearPlate();
  // REQUIRES: speed > 0 (+infinity: as fast as possible).
  void SetSpeed(double speed, TimePoint now);

  // The build report now: the machine's, with the serve loop's counts and link counters.
  BuildReport Report(TimePoint now);
  // A JSON object with the link's and the executor's state (the control socket's "status").
  std::string StatusJson(TimePoint now);

  const hwlink::MachineSession* session() const { return session_.get(); }  // null: power off
  const Machine& machine() const { return *machine_; }
  uint64_t commands_executed() const { return executed_; }
  uint64_t link_bytes() const { return bytes_rx_ + bytes_tx_; }
  const LinkSettings& settings() const { return settings_; }

 private:
  void Step(TimePoint now);
  void FireScheduled(TimePoint now);
  void Apply(const FaultSpec& fault, TimePoint now);
  void StartCommands(TimePoint now);
  void FinishCommand();
  void AccountIdle(TimePoint now);
  void PowerOff(Duration lasts, TimePoint now);
  void PowerOn(TimePoint now);
  void NoteFault(std::string kind, std::string message, TimePoint now);
  void ReportTemperatures();
  void ReportPlate();
  // A ROAD laid to its end: a road gauge reports its measurement. (Any road that laid material
  // marks the plate occupied as it executes.)
  void GaugeRoad(const hwlink::Road& road);
  hwlink::LinkStats SessionStats() const;
  void ResetWires();
  bool Noisy(LineDirection towards) const;

  LinkSettings settings_;
  TimePoint start_;
  std::unique_ptr<Machine> machine_;
  std::unique_ptr<hwlink::MachineSession> session_;  // null while the power is off
  ExecutedHook executed_hook_;
  UnplugHandler unplug_;

  // ---- The line.
  std::unique_ptr<hwlink::VirtualWire> rx_wire_, tx_wire_;  // host to machine, machine to host
  LinkNoise to_machine_, to_host_;
  std::vector<uint8_t> scratch_, noisy_;
  uint64_t bytes_rx_ = 0, bytes_tx_ = 0;
  uint64_t disconnects_ = 0;
  bool transport_up_ = true;
  TimePoint last_now_{};

  // ---- The executor. Simulated time has been accounted up to the wall time sim_wall_.
  TimePoint sim_wall_;
  bool busy_ = false;  // a command is executing until busy_until_
  TimePoint busy_until_{};
  uint64_t busy_index_ = 0;
  bool more_now_ = false;               // a batch ended with commands left to execute
  std::optional<TimePoint> dry_since_;  // the queue ran dry while building (--speed max)
  uint64_t executed_ = 0;
  int64_t last_index_ = -1;
  bool plate_occupied_ = false;  // a road was laid since the plate was last cleared

  // ---- Faults.
  std::vector<FaultSpec> scheduled_;                   // not yet fired
  std::optional<TimePoint> mute_until_, stall_until_;  // kNever: until cleared
  std::optional<TimePoint> power_back_;                // set while the power is off
  bool restarted_ = false;  // the power came back and nothing was executed since
  std::vector<FaultRecord> faults_;
  hwlink::LinkStats stats_before_;  // of the sessions lost to power failures, summed
};

}  // namespace fdm::sim
