#include "fdm/sim/serve_endpoint.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

namespace fdm::sim {

using hwlink::Clock;
using hwlink::kNever;
using Seconds = std::chrono::duration<double>;

namespace {

// Commands executed in one pass at --speed max before the loop lets I/O in again.
constexpr int kBatch = 256;
// Bytes read are handed to the session at least this often (2.6 ms at 250000 baud).
constexpr uint64_t kRxPieceBytes = 64;
// How long the power stays off, and a disconnect lasts, when the fault does not say.
constexpr hwlink::Duration kDefaultOutage = std::chrono::milliseconds(500);

double ToSeconds(hwlink::Duration d) { return Seconds(d).count(); }

hwlink::Duration FromSeconds(double s) {
  return std::chrono::duration_cast<hwlink::Duration>(Seconds(s));
}

void Add(hwlink::LinkStats& sum, const hwlink::LinkStats& s) {
  sum.frames_rx += s.frames_rx;
  sum.crc_errors += s.crc_errors;
  sum.duplicates += s.duplicates;
  sum.naks_tx += s.naks_tx;
  sum.bytes_rx += s.bytes_rx;
  sum.bytes_tx += s.bytes_tx;
  sum.resyncs += s.resyncs;
  sum.out_of_order += s.out_of_order;
  sum.handshakes += s.handshakes;
  sum.link_losses += s.link_losses;
}

}  // namespace

ServeEndpoint::ServeEndpoint(const LinkSettings& settings, const MachineModel& model,
                             TimePoint start)
    : settings_(settings),
      start_(start),
      machine_(std::make_unique<Machine>(model)),
      session_(std::make_unique<hwlink::MachineSession>(settings.machine)),
      to_machine_(settings.seed * 2),
      to_host_(settings.seed * 2 + 1),
      last_now_(start),
      sim_wall_(start),
      scheduled_(settings.faults) {
  ResetWires();
  SetNoise(settings.noise);
  ReportTemperatures();
  ReportPlate();
}

ServeEndpoint::~ServeEndpoint() = default;

void ServeEndpoint::ResetWires() {
  rx_wire_ = std::make_unique<hwlink::VirtualWire>(settings_.baud);
  tx_wire_ = std::make_unique<hwlink::VirtualWire>(settings_.baud);
}

bool ServeEndpoint::Noisy(LineDirection towards) const {
  return settings_.noise.direction == LineDirection::kBoth || settings_.noise.direction == towards;
}

void ServeEndpoint::SetNoise(const LineNoise& noise) {
  settings_.noise = noise;
  const auto rates = [&](LinkNoise& n, LineDirection towards) {
    if (Noisy(towards)) {
      n.SetRates(noise.bit_error_rate, noise.drop_rate);
    } else {
      n.SetRates(0.0, 0.0);
    }
  };
  rates(to_machine_, LineDirection::kToMachine);
  rates(to_host_, LineDirection::kToHost);
}

void ServeEndpoint::SetSpeed(double speed, TimePoint now) {
  Step(now);
  settings_.speed = speed;
}

void ServeEndpoint::OnBytes(std::span<const uint8_t> bytes, TimePoint now) {
  last_now_ = now;
  bytes_rx_ += bytes.size();
  if (mute_until_ && now >= *mute_until_) mute_until_.reset();
  // Powered off or mute: the bytes are read and nothing is done with them.
  if (session_ && !mute_until_) {
    noisy_.clear();
    to_machine_.Apply(bytes, noisy_);
    rx_wire_->Send(noisy_, now);
  }
  Step(now);
}

void ServeEndpoint::OnTimer(TimePoint now) {
  last_now_ = now;
  Step(now);
}

void ServeEndpoint::Step(TimePoint now) {
  last_now_ = now;
  FireScheduled(now);
  if (power_back_) {
    if (now < *power_back_) return AccountIdle(now);
    PowerOn(now);
  }
  if (mute_until_ && now >= *mute_until_) mute_until_.reset();
  if (stall_until_ && now >= *stall_until_) stall_until_.reset();
  if (session_ && rx_wire_->NextArrival() != kNever) {
    scratch_.clear();
    rx_wire_->Deliver(now, scratch_);
    if (!scratch_.empty()) session_->OnBytes(scratch_, now);
  }
  // An ABORT retired the command under way (a long heater wait, say): the machine stops it at
  // once. Its simulated time was counted whole when it started.
  if (busy_ && session_ && (session_->queued() == 0 || session_->exec_next() != busy_index_)) {
    busy_ = false;
    busy_until_ = now;
    sim_wall_ = std::max(sim_wall_, now);
  }
  if (session_ && session_->NextDeadline() <= now) session_->OnTimer(now);
  StartCommands(now);
  ReportTemperatures();
}

void ServeEndpoint::StartCommands(TimePoint now) {
  more_now_ = false;
  bool chained = false;  // the next command starts where the last one ended, not now
  if (busy_) {
    if (now < busy_until_) return;
    FinishCommand();
    chained = true;
  }
  if (!chained) AccountIdle(now);
  for (int n = 0; session_ && !stall_until_ && session_->CanExecute(); ++n) {
    if (n == kBatch) {
      more_now_ = true;
      break;
    }
    dry_since_.reset();
    busy_index_ = session_->exec_next();
    const size_t laid_before = machine_->measurements().size();
    const Executed done = machine_->Execute(session_->Front());
    if (machine_->measurements().size() > laid_before && !plate_occupied_) {
      plate_occupied_ = true;  // material is on the plate, whatever becomes of the command
      ReportPlate();
    }
    if (done.fault != hwlink::FaultCode::kNone) {
      session_->RaiseFault(done.fault, done.fault_message, now);
      sim_wall_ = std::max(sim_wall_, now);
      break;
    }
    restarted_ = false;
    busy_ = true;
    busy_until_ =
        settings_.max_speed() ? sim_wall_ : sim_wall_ + FromSeconds(done.seconds / settings_.speed);
    if (busy_until_ > now) return;
    FinishCommand();
  }
  AccountIdle(now);
}

void ServeEndpoint::FinishCommand() {
  busy_ = false;
  sim_wall_ = std::max(sim_wall_, busy_until_);
  // An abort that arrived meanwhile retired the command: it is not popped.
  if (!session_ || session_->queued() == 0 || session_->exec_next() != busy_index_) return;
  if (executed_hook_) executed_hook_(busy_index_, session_->Front());
  if (const auto* road = std::get_if<hwlink::Road>(&session_->Front())) GaugeRoad(*road);
  session_->PopExecuted(busy_until_);
  ++executed_;
  last_index_ = static_cast<int64_t>(busy_index_);
}

void ServeEndpoint::GaugeRoad(const hwlink::Road& road) {
  if (!settings_.road_gauge || machine_->measurements().empty()) return;
  // The report is numbered before the ROAD is popped: a host that sees it executed knows its
  // measurement is numbered.
  const RoadMeasurement& m = machine_->measurements().back();
  const auto um = [](double mm) {
    return static_cast<uint16_t>(std::clamp<long>(std::lround(mm * 1000.0), 0, 65535));
  };
  hwlink::MeasuredRoad r;
  r.index = busy_index_;
  r.z_um = static_cast<uint32_t>(std::max<long>(std::lround(m.z_mm * 1000.0), 0));
  r.thickness_um = um(m.thickness_mm);
  r.commanded_width_um = road.width_um;
  r.flow_nl_s = road.flow_nl_s;
  r.measured_width_um = um(m.laid_width_mm);
  session_->AddMeasuredRoad(r);
}

void ServeEndpoint::ReportPlate() {
  if (!session_) return;
  using hwlink::PlateState;
  session_->SetPlate(!settings_.plate_sensor ? PlateState::kUnknown
                     : plate_occupied_       ? PlateState::kOccupied
                                             : PlateState::kClear);
}

Status ServeEndpoint::ClearPlate() {
  if (!settings_.plate_sensor) {
    return Status::FailedPrecondition(
        "this machine has no plate sensor (serve it with --plate-sensor)");
  }
  if (busy_ || (session_ && session_->queued() > 0)) {
    return Status::FailedPrecondition(
        "the machine is executing its queue: the part comes off the plate once it has stopped");
  }
  plate_occupied_ = false;
  ReportPlate();
  return Status::Ok();
}

void ServeEndpoint::AccountIdle(TimePoint now) {
  if (busy_ || now <= sim_wall_) return;
  // After a power loss the machine still counts as building, but an empty queue there is a
  // restart waiting for its host, not an underrun.
  const bool dry = session_ && session_->queued() == 0 && machine_->building() && !restarted_;
  if (!dry) dry_since_.reset();
  if (settings_.max_speed()) {
    // Simulated time stands still; a dry spell is an underrun once it has lasted.
    if (dry && !dry_since_) dry_since_ = sim_wall_;
    if (dry && now - *dry_since_ >= settings_.underrun_after) machine_->Idle(0.0, true);
  } else {
    machine_->Idle(ToSeconds(now - sim_wall_) * settings_.speed, dry);
  }
  sim_wall_ = now;
}

void ServeEndpoint::ReportTemperatures() {
  if (session_) {
    session_->SetTemperatures(machine_->liquefier_decidegrees(), machine_->chamber_decidegrees());
  }
}

void ServeEndpoint::TakeOutbox(TimePoint now, std::vector<uint8_t>& out) {
  last_now_ = now;
  if (session_ && tx_wire_->Idle(now)) {
    scratch_.clear();
    session_->TakeOutbox(now, scratch_);
    // Mute: the machine's transmitter is dead; what it sends is lost.
    if (!scratch_.empty() && !mute_until_) {
      noisy_.clear();
      to_host_.Apply(scratch_, noisy_);
      tx_wire_->Send(noisy_, now);
    }
  }
  const size_t before = out.size();
  tx_wire_->Deliver(now, out);
  bytes_tx_ += out.size() - before;
}

hwlink::TimePoint ServeEndpoint::NextDeadline() const {
  TimePoint t = kNever;
  const auto consider = [&](TimePoint c) { t = std::min(t, c); };
  if (more_now_) consider(last_now_);
  if (busy_) consider(busy_until_);
  if (power_back_) consider(*power_back_);
  if (mute_until_) consider(*mute_until_);
  if (stall_until_) consider(*stall_until_);
  for (const FaultSpec& f : scheduled_) {
    if (f.at_s) consider(start_ + FromSeconds(*f.at_s));
  }
  if (session_) {
    consider(session_->NextDeadline());
    // A read may hold many frames: hand them over in pieces as they arrive on the line, not
    // all when its last byte does, so each frame is acknowledged as soon as it is in.
    const TimePoint rx = rx_wire_->NextArrival();
    if (rx != kNever) consider(std::min(rx, last_now_ + rx_wire_->WireTime(kRxPieceBytes)));
    // Bytes still on the virtual line: they are written once they have left it. Bytes that
    // have arrived wait for the transport's next write, which asks for them itself.
    const TimePoint tx = std::min(tx_wire_->NextArrival(), tx_wire_->busy_until());
    if (tx > last_now_) consider(tx);
  }
  if (dry_since_ && settings_.max_speed()) {
    const TimePoint due = *dry_since_ + settings_.underrun_after;
    if (due > last_now_) consider(due);
  }
  return t;
}

void ServeEndpoint::OnTransportUp(TimePoint now) {
  transport_up_ = true;
  ResetWires();
  if (session_) session_->OnTransportUp(now);
  Step(now);
}

void ServeEndpoint::OnTransportDown(TimePoint now) {
  transport_up_ = false;
  ++disconnects_;
  ResetWires();  // bytes on the line are lost with it
  if (session_) session_->OnTransportDown(now);
  Step(now);
}

std::string ServeEndpoint::DumpDiagnostics(TimePoint now) const {
  if (!session_) return "the machine is powered off\n";
  return session_->DumpDiagnostics(now);
}

void ServeEndpoint::FireScheduled(TimePoint now) {
  for (size_t i = 0; i < scheduled_.size();) {
    const FaultSpec& f = scheduled_[i];
    const bool due = (f.at_s && now >= start_ + FromSeconds(*f.at_s)) ||
                     (f.after_bytes && link_bytes() >= *f.after_bytes) ||
                     (!f.at_s && !f.after_bytes);
    if (!due) {
      ++i;
      continue;
    }
    const FaultSpec fire = f;
    scheduled_.erase(scheduled_.begin() + static_cast<std::ptrdiff_t>(i));
    Apply(fire, now);
  }
}

Status ServeEndpoint::Inject(const FaultSpec& fault, TimePoint now) {
  if (fault.kind == FaultKind::kDisconnect && !unplug_) {
    return Status::FailedPrecondition("this machine has no line to unplug");
  }
  Step(now);
  Apply(fault, now);
  Step(now);
  return Status::Ok();
}

void ServeEndpoint::Apply(const FaultSpec& f, TimePoint now) {
  const std::optional<TimePoint> until =
      f.lasts ? std::optional<TimePoint>(now + *f.lasts) : std::optional<TimePoint>(kNever);
  const std::string lasting =
      f.lasts ? fmt::format(" for {:.3f} s", ToSeconds(*f.lasts)) : std::string(" until cleared");
  switch (f.kind) {
    case FaultKind::kDisconnect: {
      const Duration lasts = f.lasts.value_or(kDefaultOutage);
      NoteFault("disconnect", fmt::format("the line was unplugged for {:.3f} s", ToSeconds(lasts)),
                now);
      if (unplug_) unplug_(lasts);
      break;
    }
    case FaultKind::kMute:
      mute_until_ = until;
      NoteFault("mute", "the machine reads but does not answer" + lasting, now);
      break;
    case FaultKind::kStall:
      stall_until_ = until;
      NoteFault("stall", "the machine stopped draining its queue" + lasting, now);
      break;
    case FaultKind::kPowerLoss:
      PowerOff(f.lasts.value_or(kDefaultOutage), now);
      break;
    case FaultKind::kFilamentOut:
      machine_->RunOutOfFilament(f.after_mm3);  // the machine records the fault it raises
      break;
    case FaultKind::kHeaterLiquefier:
    case FaultKind::kHeaterChamber: {
      const bool liq = f.kind == FaultKind::kHeaterLiquefier;
      machine_->FailHeater(liq ? hwlink::Heater::kLiquefier : hwlink::Heater::kChamber);
      break;  // the machine records it
    }
  }
}

void ServeEndpoint::PowerOff(Duration lasts, TimePoint now) {
  AccountIdle(now);
  if (session_) Add(stats_before_, session_->stats());
  session_.reset();
  busy_ = false;
  more_now_ = false;
  dry_since_.reset();
  mute_until_.reset();
  stall_until_.reset();
  machine_->PowerLoss();  // records the fault; keeps the deposit
  restarted_ = true;
  ResetWires();
  power_back_ = now + lasts;
}

void ServeEndpoint::PowerOn(TimePoint now) {
  power_back_.reset();
  hwlink::MachineConfig config = settings_.machine;
  config.first_index = 0;  // a machine that restarts knows no index
  session_ = std::make_unique<hwlink::MachineSession>(config);
  if (!transport_up_) session_->OnTransportDown(now);
  sim_wall_ = std::max(sim_wall_, now);
  ReportTemperatures();
  ReportPlate();  // the part, if any, is still on the plate
}

void ServeEndpoint::Refill() {
  machine_->RunOutOfFilament(std::numeric_limits<double>::infinity());
}

void ServeEndpoint::NoteFault(std::string kind, std::string message, TimePoint) {
  FaultRecord r;
  r.at_s = machine_->now_s();
  r.kind = std::move(kind);
  r.message = std::move(message);
  r.command_index = session_ ? session_->exec_next() : 0;
  faults_.push_back(std::move(r));
}

hwlink::LinkStats ServeEndpoint::SessionStats() const {
  hwlink::LinkStats s = stats_before_;
  if (session_) Add(s, session_->stats());
  return s;
}

BuildReport ServeEndpoint::Report(TimePoint now) {
  Step(now);
  BuildReport r = machine_->Report();
  r.commands_executed = executed_;
  r.last_executed_index = last_index_;
  const hwlink::LinkStats s = SessionStats();
  r.link.frames_received = s.frames_rx;
  r.link.crc_errors = s.crc_errors;
  r.link.retransmissions_seen = s.duplicates;
  r.link.naks_sent = s.naks_tx;
  r.link.disconnects = disconnects_;
  r.faults.insert(r.faults.end(), faults_.begin(), faults_.end());
  std::stable_sort(r.faults.begin(), r.faults.end(),
                   [](const FaultRecord& a, const FaultRecord& b) { return a.at_s < b.at_s; });
  return r;
}

std::string ServeEndpoint::StatusJson(TimePoint now) {
  Step(now);
  nlohmann::json j;
  j["powered"] = session_ != nullptr;
  if (session_) {
    j["state"] = std::string(hwlink::MachineStateName(session_->state()));
    j["linked"] = session_->linked();
    j["exec_next"] = session_->exec_next();
    j["recv_next"] = session_->recv_next();
    j["queued_commands"] = session_->queued();
    j["plate"] = std::string(hwlink::PlateStateName(session_->plate()));
    j["reports_end"] = session_->reports_end();
  }
  j["commands_executed"] = executed_;
  j["simulated_s"] = machine_->now_s();
  j["wall_s"] = ToSeconds(now - start_);
  j["speed_factor"] =
      settings_.max_speed() ? nlohmann::json("max") : nlohmann::json(settings_.speed);
  j["building"] = machine_->building();
  j["mute"] = mute_until_.has_value();
  j["stall"] = stall_until_.has_value();
  j["bit_error_rate_per_bit"] = settings_.noise.bit_error_rate;
  j["drop_rate_per_byte"] = settings_.noise.drop_rate;
  j["noise_direction"] = std::string(LineDirectionName(settings_.noise.direction));
  j["bits_flipped"] = to_machine_.bits_flipped() + to_host_.bits_flipped();
  j["bytes_dropped"] = to_machine_.bytes_dropped() + to_host_.bytes_dropped();
  j["link_bytes"] = link_bytes();
  j["disconnects"] = disconnects_;
  j["liquefier_c"] = machine_->liquefier_decidegrees() / 10.0;
  j["chamber_c"] = machine_->chamber_decidegrees() / 10.0;
  return j.dump();
}

}  // namespace fdm::sim
