// Logger: fdmd's log lines on one file descriptor, stderr unless told otherwise. When that
// descriptor is the journal's stream (JOURNAL_STREAM holds its device and inode, systemd.exec(5))
// each line starts with its syslog priority, "<3>" error, "<4>" warning, "<6>" info, "<7>" debug,
// which journald keeps as the entry's priority (journalctl -p warning); the unit names the
// program. Otherwise lines read "fdmd: error: ...", "fdmd: warning: ...", "fdmd: ..." (info) and
// "fdmd: debug: ...".
//
// Each message ends in one newline; a message of several lines (a list of configuration
// mistakes) is written as several lines, each with the prefix, so each is a journal entry of the
// message's priority. A message is written by one write (continued after a short one) under the
// logger's mutex, so the lines of several threads never interleave. Messages less important than
// max_priority are dropped.
//
// Logging never fails its caller: a line the descriptor does not take (a closed stream, a full
// disk) is lost. A socket (the journal's stream is one) is written with MSG_NOSIGNAL, so a
// journald that went away does not kill the daemon with SIGPIPE.
//
// Thread-safety: thread-safe; share one Logger between the daemon's threads.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "fdm/common/thread_annotations.h"

namespace fdm::systemd {

// Syslog priorities (syslog(3)), the ones the daemon uses.
enum class Priority : int { kError = 3, kWarning = 4, kInfo = 6, kDebug = 7 };

struct LoggerOptions {
  int fd = 2;  // REQUIRES: open for writing while the Logger lives; not closed by it
  std::string program = "fdmd";             // the prefix of plain lines
  Priority max_priority = Priority::kInfo;  // less important messages (kDebug) are dropped
  // Journal prefixes or plain lines; unset: decided once from JOURNAL_STREAM and the descriptor.
  std::optional<bool> journal;
};

class Logger {
 public:
  explicit Logger(LoggerOptions options = {});
  Logger(const Logger&) = delete;
  Logger& operator=(const Logger&) = delete;

  void Log(Priority priority, std::string_view message) EXCLUDES(mu_);
  void Error(std::string_view message) { Log(Priority::kError, message); }
  void Warning(std::string_view message) { Log(Priority::kWarning, message); }
  void Info(std::string_view message) { Log(Priority::kInfo, message); }
  void Debug(std::string_view message) { Log(Priority::kDebug, message); }

  // True when lines carry journal priorities.
  bool journal() const { return journal_; }
  Priority max_priority() const { return max_priority_; }

  // The text Log writes for a message: every line of it with its prefix, each ending in '\n'.
  std::string Format(Priority priority, std::string_view message) const;

 private:
  void Write(std::string_view text) REQUIRES(mu_);

  const int fd_;
  const std::string program_;
  const Priority max_priority_;
  const bool journal_;
  const bool socket_;  // the descriptor is a socket: send with MSG_NOSIGNAL
  Mutex mu_;           // one message at a time on the descriptor
};

// True when `fd` is the stream `journal_stream` names: "DEVICE:INODE" in decimal, as systemd sets
// JOURNAL_STREAM. False for an empty or malformed value, or one of another file.
bool IsJournalStream(int fd, std::string_view journal_stream);

// IsJournalStream(fd, the JOURNAL_STREAM of the environment); false when it is unset.
bool WritesToJournal(int fd);

}  // namespace fdm::systemd
