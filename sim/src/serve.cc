#include "fdm/sim/serve.h"

#include <fmt/format.h>

#include <condition_variable>
#include <nlohmann/json.hpp>

#include "fdm/hwlink/serial_transport.h"
#include "fdm/sim/control_socket.h"
#include "fdm/sim/pty_device.h"

namespace fdm::sim {

using hwlink::Clock;
using Json = nlohmann::json;

namespace {

// The longest a control request waits for the I/O thread.
constexpr auto kControlTimeout = std::chrono::seconds(5);

std::string OkLine(Json body) {
  body["ok"] = true;
  return body.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// The request without its "op", for the parsers of its fields; InvalidArgument naming a key
// that `op` does not take.
Result<std::string> Fields(Json request, std::string_view op,
                           std::initializer_list<std::string_view> allowed) {
  request.erase("op");
  for (auto it = request.begin(); it != request.end(); ++it) {
    bool ok = false;
    for (std::string_view k : allowed) ok = ok || it.key() == k;
    if (!ok) {
      return Status::InvalidArgument(fmt::format("\"{}\" takes no key \"{}\"", op, it.key()));
    }
  }
  return request.dump();
}

}  // namespace

Result<std::unique_ptr<Server>> Server::Start(const ServeOptions& options,
                                              ServeEndpoint::ExecutedHook hook) {
  std::unique_ptr<Server> s(new Server());
  s->options_ = options;
  FDM_ASSIGN_OR_RETURN(s->pty_, PtyDevice::Create(options.link_path));
  s->endpoint_ = std::make_unique<ServeEndpoint>(options.link, options.model, Clock::now());
  s->endpoint_->SetExecutedHook(std::move(hook));
  Server* raw = s.get();
  s->endpoint_->SetUnplugHandler([raw](hwlink::Duration lasts) {
    // On the I/O thread: the adapter goes, the transport notices at once (Disconnect is
    // posted, so it runs after this burst of work) and reopens when the pty is back.
    raw->pty_->Unplug(Clock::now() + lasts);
    raw->transport_->Disconnect("unplugged by a disconnect fault");
  });
  hwlink::SerialOptions serial;
  serial.device = s->pty_->host_path();
  serial.baud = options.link.baud;
  serial.exclusive = false;
  serial.host_side = false;
  serial.reconnect_min = std::chrono::milliseconds(5);
  serial.reconnect_max = std::chrono::milliseconds(20);
  serial.open = [raw] { return raw->pty_->Open(); };
  FDM_ASSIGN_OR_RETURN(s->transport_, hwlink::SerialTransport::Start(serial, *s->endpoint_));
  if (!options.control_path.empty()) {
    auto control = ControlSocket::Start(
        options.control_path, [raw](std::string_view line) { return raw->Control(line); });
    if (!control) {
      s->Stop();
      return control.error();
    }
    s->control_ = std::move(*control);
  }
  return s;
}

Server::~Server() { Stop(); }

std::string Server::host_path() const { return pty_->host_path(); }
std::string Server::slave_path() const { return pty_->slave_path(); }

void Server::Stop() {
  std::lock_guard<std::mutex> lock(stop_mu_);
  if (stopped_) return;
  stopped_ = true;
  if (control_) control_->Stop();
  if (transport_) transport_->Stop();
}

BuildReport Server::FinalReport() { return endpoint_->Report(Clock::now()); }

Status Server::OnIoThread(const std::function<void()>& fn) {
  {
    std::lock_guard<std::mutex> lock(stop_mu_);
    if (stopped_) return Status::Unavailable("the simulator has stopped serving");
  }
  // `fn` refers to the caller's locals: once the caller gave up waiting it must not run, and once
  // it runs the caller waits for it to end.
  struct Done {
    std::mutex mu;
    std::condition_variable cv;
    bool started = false, done = false, abandoned = false;
  };
  auto done = std::make_shared<Done>();
  transport_->Post([fn, done] {
    {
      std::lock_guard<std::mutex> lock(done->mu);
      if (done->abandoned) return;
      done->started = true;
    }
    fn();
    std::lock_guard<std::mutex> lock(done->mu);
    done->done = true;
    done->cv.notify_all();
  });
  std::unique_lock<std::mutex> lock(done->mu);
  if (!done->cv.wait_for(lock, kControlTimeout, [&] { return done->done; })) {
    if (!done->started) {
      done->abandoned = true;
      return Status::Unavailable("the simulator's I/O thread did not answer within 5 s");
    }
    done->cv.wait(lock, [&] { return done->done; });
  }
  return Status::Ok();
}

Result<BuildReport> Server::Report() {
  BuildReport report;
  FDM_RETURN_IF_ERROR(OnIoThread([&] { report = endpoint_->Report(Clock::now()); }));
  return report;
}

std::string Server::Control(std::string_view line) {
  Json request = Json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (request.is_discarded()) {
    return ControlSocket::ErrorLine("the request is not valid JSON (one object per line)");
  }
  if (!request.is_object() || !request.contains("op") || !request["op"].is_string()) {
    return ControlSocket::ErrorLine(
        "a request is a JSON object with a string \"op\": status, report, fault, noise, "
        "clear, speed, plate-clear");
  }
  const std::string op = request["op"];
  Status status;
  Json body;
  if (op == "status") {
    std::string state;
    status = OnIoThread([&] { state = endpoint_->StatusJson(Clock::now()); });
    if (status.ok()) {
      body["status"] = Json::parse(state);
      body["pty"] = slave_path();
      body["link"] = host_path();
    }
  } else if (op == "report") {
    Result<BuildReport> report = Report();
    status = report.status();
    if (report) body["report"] = Json::parse(BuildReportJson(*report), nullptr, false);
  } else if (op == "fault") {
    Result<std::string> fields = Fields(request, op, {"kind", "lasts_ms", "after_mm3"});
    Result<FaultSpec> fault =
        fields ? ParseFaultJson(*fields, "fault") : Result<FaultSpec>(fields.error());
    status = fault.status();
    if (fault) {
      Status injected;
      status = OnIoThread([&] { injected = endpoint_->Inject(*fault, Clock::now()); });
      if (status.ok()) status = injected;
      if (status.ok()) body["fault"] = std::string(FaultKindName(fault->kind));
    }
  } else if (op == "noise" || op == "speed") {
    Result<std::string> fields =
        op == "noise" ? Fields(request, op,
                               {"bit_error_rate_per_bit", "drop_rate_per_byte", "noise_direction"})
                      : Fields(request, op, {"speed_factor"});
    status = fields.status();
    if (fields) {
      LinkSettings changed;
      status = OnIoThread([&] { changed = endpoint_->settings(); });
      if (op == "noise") changed.noise = LineNoise{};
      if (status.ok()) status = ApplyLinkJson(*fields, op, changed);
      if (status.ok()) {
        status = OnIoThread([&] {
          if (op == "noise") {
            endpoint_->SetNoise(changed.noise);
          } else {
            endpoint_->SetSpeed(changed.speed, Clock::now());
          }
        });
      }
    }
  } else if (op == "clear") {
    const std::string kind = request.value("kind", std::string());
    if (kind != "mute" && kind != "stall" && kind != "noise" && kind != "filament" &&
        kind != "heater" && kind != "all") {
      status = Status::InvalidArgument(
          "\"clear\" needs \"kind\": mute, stall, noise, filament (a new spool), heater (the "
          "failed heaters repaired) or all; a power loss or a disconnect ends by itself");
    } else {
      status = OnIoThread([&] {
        if (kind == "mute" || kind == "all") endpoint_->ClearMute();
        if (kind == "stall" || kind == "all") endpoint_->ClearStall();
        if (kind == "noise" || kind == "all") endpoint_->SetNoise(LineNoise{});
        if (kind == "filament" || kind == "all") endpoint_->Refill();
        if (kind == "heater" || kind == "all") endpoint_->RepairHeaters();
      });
    }
  } else if (op == "plate-clear") {
    Status cleared;
    status = OnIoThread([&] { cleared = endpoint_->ClearPlate(); });
    if (status.ok()) status = cleared;
    if (status.ok()) body["plate"] = "clear";
  } else {
    status = Status::InvalidArgument(fmt::format(
        "unknown op \"{}\" (status, report, fault, noise, clear, speed, plate-clear)", op));
  }
  if (!status.ok()) return ControlSocket::ErrorLine(status.message());
  return OkLine(std::move(body));
}

}  // namespace fdm::sim
