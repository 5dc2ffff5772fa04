// SessionSlot: the link endpoint a machine's transport carries, forwarding to the host session
// the runner holds now. A session that failed (the machine lost its state, so its indices cannot
// be reconciled) is replaced by a new one without reopening the device: the new session starts
// its handshake at once if the line is up.
//
// Thread-safety: none; used on the transport's I/O thread only.
#pragma once

#include <memory>

#include "fdm/hwlink/host_session.h"

namespace fdm::fdmd {

class SessionSlot final : public hwlink::LinkEndpoint {
 public:
  explicit SessionSlot(const hwlink::HostConfig& config)
      : session_(std::make_unique<hwlink::HostSession>(config)) {}

  hwlink::HostSession& session() { return *session_; }
  const hwlink::HostSession& session() const { return *session_; }
  void Replace(const hwlink::HostConfig& config, hwlink::TimePoint now) {
    session_ = std::make_unique<hwlink::HostSession>(config);
    if (!up_) session_->OnTransportDown(now);
  }

  void OnBytes(std::span<const uint8_t> bytes, hwlink::TimePoint now) override {
    session_->OnBytes(bytes, now);
  }
  void OnTimer(hwlink::TimePoint now) override { session_->OnTimer(now); }
  void TakeOutbox(hwlink::TimePoint now, std::vector<uint8_t>& out) override {
    session_->TakeOutbox(now, out);
  }
  hwlink::TimePoint NextDeadline() const override { return session_->NextDeadline(); }
  void OnTransportUp(hwlink::TimePoint now) override {
    up_ = true;
    session_->OnTransportUp(now);
  }
  void OnTransportDown(hwlink::TimePoint now) override {
    up_ = false;
    session_->OnTransportDown(now);
  }
  std::string DumpDiagnostics(hwlink::TimePoint now) const override {
    return session_->DumpDiagnostics(now);
  }

 private:
  std::unique_ptr<hwlink::HostSession> session_;
  bool up_ = true;
};

}  // namespace fdm::fdmd
