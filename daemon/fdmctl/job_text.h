// The words fdmctl uses for jobs as fdmd gives them (GET /v1/jobs/{id}, GET /v1/machines/{name}):
// what a job waits for or is doing, with the command that moves it on; its state changes; and
// how a followed job ended.
//
// Thread-safety: pure functions (the local time zone is read).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace fdm::cli {

// The states of a job that has not ended, as GET /v1/jobs?state= takes them.
inline constexpr const char* kUnfinishedStates = "queued,slicing,ready,printing,paused";

// True for the states a followed job stops in: done, failed, cancelled, interrupted (which waits
// for an operator), and "deleted".
bool IsEndState(std::string_view state);

// The reason of the job's last event ("" when the job has no "events", as in a list).
std::string LastReason(const nlohmann::json& job);

// The job's state and what it is waiting for or doing, from its machine (`machine`: the
// machine's answer, or null when it is not known): "queued, waiting to be sliced", "ready,
// waiting for the plate of sim to be confirmed clear: fdmctl plate-clear sim", "printing on sim
// (pausing)", "paused (filament out): fdmctl resume 12 goes on".
std::string JobSituation(const nlohmann::json& job, const nlohmann::json* machine,
                         int64_t now_unix_ms);

// One state change from a job's "events": "21:18:16  job 1  queued -> slicing  slicing
// started (fdmd)" (the time shortened against `now_unix_ms`).
std::string EventLine(int64_t job, const nlohmann::json& event, int64_t now_unix_ms);

// The line that ends following a job: "job 1 done: built: 7315 commands in 0:00:04", and for an
// interrupted job what to do next.
std::string EndLine(const nlohmann::json& job);

// A machine in one line: "sim: link connected, idle, plate not confirmed clear".
std::string MachineSummary(const nlohmann::json& machine);

}  // namespace fdm::cli
