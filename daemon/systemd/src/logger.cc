#include "fdm/systemd/logger.h"

#include <errno.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <utility>

#include <fmt/format.h>

namespace fdm::systemd {
namespace {

bool IsSocket(int fd) {
  struct stat st {};
  return ::fstat(fd, &st) == 0 && S_ISSOCK(st.st_mode);
}

// A decimal number that is the whole of `text`.
bool ParseDecimal(std::string_view text, uint64_t& value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return !text.empty() && ec == std::errc() && ptr == end;
}

std::string_view PlainLevel(Priority priority) {
  switch (priority) {
    case Priority::kError:
      return "error: ";
    case Priority::kWarning:
      return "warning: ";
    case Priority::kInfo:
      return "";
    case Priority::kDebug:
      return "debug: ";
  }
  return "";
}

}  // namespace

bool IsJournalStream(int fd, std::string_view journal_stream) {
  const size_t colon = journal_stream.find(':');
  if (colon == std::string_view::npos) return false;
  uint64_t device = 0;
  uint64_t inode = 0;
  if (!ParseDecimal(journal_stream.substr(0, colon), device) ||
      !ParseDecimal(journal_stream.substr(colon + 1), inode)) {
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) return false;
  return static_cast<uint64_t>(st.st_dev) == device && static_cast<uint64_t>(st.st_ino) == inode;
}

bool WritesToJournal(int fd) {
  const char* journal_stream = std::getenv("JOURNAL_STREAM");
  return journal_stream != nullptr && IsJournalStream(fd, journal_stream);
}

Logger::Logger(LoggerOptions options)
    : fd_(options.fd),
      program_(std::move(options.program)),
      max_priority_(options.max_priority),
      journal_(options.journal.value_or(WritesToJournal(options.fd))),
      socket_(IsSocket(options.fd)) {}

std::string Logger::Format(Priority priority, std::string_view message) const {
  if (message.ends_with('\n')) message.remove_suffix(1);
  const std::string prefix = journal_ ? fmt::format("<{}>", static_cast<int>(priority))
                                      : fmt::format("{}: {}", program_, PlainLevel(priority));
  std::string text;
  text.reserve(message.size() + prefix.size() + 1);
  while (true) {
    const size_t end = message.find('\n');
    text += prefix;
    text += message.substr(0, end);
    text += '\n';
    if (end == std::string_view::npos) break;
    message.remove_prefix(end + 1);
  }
  return text;
}

void Logger::Log(Priority priority, std::string_view message) {
  if (static_cast<int>(priority) > static_cast<int>(max_priority_)) return;
  const std::string text = Format(priority, message);
  MutexLock lock(mu_);
  Write(text);
}

void Logger::Write(std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = socket_ ? ::send(fd_, text.data(), text.size(), MSG_NOSIGNAL)
                              : ::write(fd_, text.data(), text.size());
    if (n >= 0) {
      text.remove_prefix(static_cast<size_t>(n));
    } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
      pollfd p{fd_, POLLOUT, 0};  // a non-blocking descriptor: wait until it takes more
      if (::poll(&p, 1, -1) < 0 && errno != EINTR) return;
    } else if (errno != EINTR) {
      return;  // closed or full: the line is lost, the caller goes on
    }
  }
}

}  // namespace fdm::systemd
