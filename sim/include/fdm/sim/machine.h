// Machine: the simulated FDM 1600's physical side. It executes the program's commands one at a
// time in simulated time: motion with acceleration-limited profiles, heaters with a first-order
// model, material laid at the width the material model gives (not calibdb's defaults), deposited
// into a column model. It knows nothing of the link: the serve loop feeds it the commands of a
// MachineSession's queue, offline replay those of a program file or a G-code file, and both tell
// it when simulated time passes with nothing to execute.
//
// Guarantees: simulated time only moves forward; a command that faults is not completed and the
// machine stays where it stopped; what was deposited is kept across a power loss.
//
// Thread-safety: none. Drive it from one thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/wire.h"
#include "fdm/sim/build_report.h"
#include "fdm/sim/machine_model.h"

namespace fdm::sim {

class Deposit;  // deposit.h: the column model of what was laid

// What executing one command did.
struct Executed {
  // Simulated time the command took; for a waiting SET_TEMPERATURE, until the target was reached.
  double seconds = 0.0;
  hwlink::FaultCode fault = hwlink::FaultCode::kNone;  // kNone unless the machine stopped here
  std::string fault_message;                           // names what a real machine would notice
};

class Machine {
 public:
  explicit Machine(const MachineModel& model);
  ~Machine();
  Machine(const Machine&) = delete;
  Machine& operator=(const Machine&) = delete;

  // Executes `command` from the machine's current state and advances simulated time by what it
  // took. A move outside the envelope faults with kAxisLimit, a road after the filament ran out
  // with kFilamentOut, a road or wait with a failed heater with kHeaterFailure.
  Executed Execute(const hwlink::Command& command);

  // `seconds` of simulated time pass with nothing to execute (heaters keep ramping). With
  // `starved`, the queue ran dry while building: an underrun is counted once per dry spell, with
  // the z step and the head position, and, as on a real machine, a blob is left there (a disc
  // 1.5 times the last road's laid width, one layer thick).
  void Idle(double seconds, bool starved);

  // Faults injected from outside.
  void PowerLoss();                         // heaters off; head position and homing lost
  void RunOutOfFilament(double after_mm3);  // roads fault once this much more has been laid
  void FailHeater(hwlink::Heater heater);   // the heater stops heating from now on
  void RepairHeaters();                     // every failed heater heats again

  double now_s() const;   // simulated seconds since power-up
  bool building() const;  // a Z_STEP or ROAD was executed since power-up and no END yet
  int16_t liquefier_decidegrees() const;
  int16_t chamber_decidegrees() const;

  // What was built so far; the link counters are the caller's to fill in. Walks the deposit
  // for its volume: time proportional to the cells built on.
  BuildReport Report() const;
  const Deposit& deposit() const;

  // Every road laid so far, in order (what a calibration would measure).
  const std::vector<RoadMeasurement>& measurements() const;
  const MachineModel& model() const;
  // Changes the head-speed setting of ROADs (MachineModel::road_speed_mm_s; 0: each road's
  // speed from its width and flow). G-code replay sets 0, since G-code gives every move's speed.
  void SetRoadSpeed(double mm_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm::sim
