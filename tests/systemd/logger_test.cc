// The logger on real descriptors: a socket pair standing for the journal's stream (named in
// JOURNAL_STREAM as systemd does), pipes and files for a terminal or a redirect, and several
// threads writing lines longer than a pipe takes at once.
#include "fdm/systemd/logger.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace {

using fdm::systemd::IsJournalStream;
using fdm::systemd::Logger;
using fdm::systemd::LoggerOptions;
using fdm::systemd::Priority;
using fdm::systemd::WritesToJournal;

// "DEVICE:INODE" of a descriptor, as systemd writes JOURNAL_STREAM.
std::string StreamId(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) ADD_FAILURE() << "fstat: " << std::strerror(errno);
  return fmt::format("{}:{}", static_cast<uint64_t>(st.st_dev), static_cast<uint64_t>(st.st_ino));
}

// Two descriptors, closed at the end: connected stream sockets (the journal's stream is one) or
// a pipe (a terminal or a redirect); fd[1] of a pipe is its writing end.
class FdPair {
 public:
  enum Kind { kSocketPair, kPipe };
  explicit FdPair(Kind kind) {
    const int r = kind == kSocketPair ? ::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fd)
                                      : ::pipe2(fd, O_CLOEXEC);
    if (r != 0) ADD_FAILURE() << "cannot make a descriptor pair: " << std::strerror(errno);
  }
  ~FdPair() {
    Close(0);
    Close(1);
  }
  FdPair(const FdPair&) = delete;
  FdPair& operator=(const FdPair&) = delete;

  void Close(int i) {
    if (fd[i] >= 0) ::close(fd[i]);
    fd[i] = -1;
  }

  int fd[2] = {-1, -1};
};

// Everything readable on `fd` without waiting long.
std::string Drain(int fd) {
  std::string out;
  char buf[65536];
  pollfd p{fd, POLLIN, 0};
  while (::poll(&p, 1, 100) == 1) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  return out;
}

// Sets JOURNAL_STREAM (nullptr: unsets it) for the test's life.
class JournalStreamEnv {
 public:
  explicit JournalStreamEnv(const std::string* value) {
    if (value) {
      ::setenv("JOURNAL_STREAM", value->c_str(), 1);
    } else {
      ::unsetenv("JOURNAL_STREAM");
    }
  }
  ~JournalStreamEnv() { ::unsetenv("JOURNAL_STREAM"); }
  JournalStreamEnv(const JournalStreamEnv&) = delete;
  JournalStreamEnv& operator=(const JournalStreamEnv&) = delete;
};

// Options for a logger on `fd`; `journal` unset: decided from JOURNAL_STREAM.
LoggerOptions On(int fd, Priority max_priority = Priority::kInfo,
                 std::optional<bool> journal = std::nullopt, std::string program = "fdmd") {
  LoggerOptions o;
  o.fd = fd;
  o.max_priority = max_priority;
  o.journal = journal;
  o.program = std::move(program);
  return o;
}

void LogAllFour(Logger& log) {
  log.Error("cannot open /dev/ttyUSB0: Permission denied");
  log.Warning("p400: link lost");
  log.Info("serving 2 machines");
  log.Debug("frame 12 acknowledged");
}

TEST(LoggerTest, JournalStreamIsRecognisedByDeviceAndInode) {
  FdPair journal(FdPair::kSocketPair);
  FdPair other(FdPair::kPipe);
  EXPECT_TRUE(IsJournalStream(journal.fd[0], StreamId(journal.fd[0])));
  EXPECT_FALSE(IsJournalStream(other.fd[1], StreamId(journal.fd[0])));
  EXPECT_FALSE(IsJournalStream(journal.fd[0], StreamId(other.fd[1])));
  const std::string id = StreamId(journal.fd[0]);
  for (const std::string& bad :
       {std::string(), std::string("12"), id + ":", id + ":7", " " + id, id + " ", ":" + id,
        std::string("a:b"), std::string("-1:-1"), id.substr(0, id.find(':') + 1)}) {
    EXPECT_FALSE(IsJournalStream(journal.fd[0], bad)) << "'" << bad << "'";
  }
  EXPECT_FALSE(IsJournalStream(-1, id));
}

TEST(LoggerTest, LinesToTheJournalCarryTheirPriority) {
  FdPair journal(FdPair::kSocketPair);
  const std::string id = StreamId(journal.fd[0]);
  JournalStreamEnv env(&id);
  EXPECT_TRUE(WritesToJournal(journal.fd[0]));
  Logger log(On(journal.fd[0], Priority::kDebug));
  EXPECT_TRUE(log.journal());
  LogAllFour(log);
  EXPECT_EQ(Drain(journal.fd[1]),
            "<3>cannot open /dev/ttyUSB0: Permission denied\n"
            "<4>p400: link lost\n"
            "<6>serving 2 machines\n"
            "<7>frame 12 acknowledged\n");
}

TEST(LoggerTest, PlainLinesNameTheProgramAndTheLevel) {
  FdPair terminal(FdPair::kPipe);
  JournalStreamEnv env(nullptr);
  Logger log(On(terminal.fd[1], Priority::kDebug));
  EXPECT_FALSE(log.journal());
  LogAllFour(log);
  EXPECT_EQ(Drain(terminal.fd[0]),
            "fdmd: error: cannot open /dev/ttyUSB0: Permission denied\n"
            "fdmd: warning: p400: link lost\n"
            "fdmd: serving 2 machines\n"
            "fdmd: debug: frame 12 acknowledged\n");
}

TEST(LoggerTest, StderrRedirectedAwayFromTheJournalIsPlain) {
  // systemd set JOURNAL_STREAM, then stderr was redirected (fdmd ... 2>file): the variable
  // names another file, so the lines are plain.
  FdPair journal(FdPair::kSocketPair);
  FdPair redirected(FdPair::kPipe);
  const std::string id = StreamId(journal.fd[0]);
  JournalStreamEnv env(&id);
  Logger log(On(redirected.fd[1]));
  EXPECT_FALSE(log.journal());
  log.Warning("p400: link lost");
  EXPECT_EQ(Drain(redirected.fd[0]), "fdmd: warning: p400: link lost\n");
}

TEST(LoggerTest, LessImportantMessagesAreDropped) {
  FdPair out(FdPair::kPipe);
  Logger log(On(out.fd[1], Priority::kInfo, true));
  LogAllFour(log);
  EXPECT_EQ(Drain(out.fd[0]),
            "<3>cannot open /dev/ttyUSB0: Permission denied\n<4>p400: link lost\n"
            "<6>serving 2 machines\n");
  Logger errors(On(out.fd[1], Priority::kError, false));
  LogAllFour(errors);
  EXPECT_EQ(Drain(out.fd[0]), "fdmd: error: cannot open /dev/ttyUSB0: Permission denied\n");
}

TEST(LoggerTest, EveryLineOfAMessageHasThePrefix) {
  FdPair out(FdPair::kPipe);
  Logger journal(On(out.fd[1], Priority::kInfo, true));
  journal.Error("fdmd.conf has 2 mistakes:\nfdmd.conf:4: colour: unknown key\n\nfdmd.conf:9: x\n");
  EXPECT_EQ(Drain(out.fd[0]),
            "<3>fdmd.conf has 2 mistakes:\n<3>fdmd.conf:4: colour: unknown key\n<3>\n"
            "<3>fdmd.conf:9: x\n");
  Logger plain(On(out.fd[1], Priority::kInfo, false, "fdm-sim"));
  plain.Warning("one\ntwo");
  plain.Info("");
  EXPECT_EQ(Drain(out.fd[0]), "fdm-sim: warning: one\nfdm-sim: warning: two\nfdm-sim: \n");
}

TEST(LoggerTest, LinesOfManyThreadsNeverInterleave) {
  // Lines of 20 KB, longer than a pipe writes at once (PIPE_BUF, 4 KiB), from four threads
  // while a reader drains the pipe: a line written in pieces, or prefix and text apart, would
  // show another thread's bytes inside it.
  FdPair out(FdPair::kPipe);
  Logger log(On(out.fd[1], Priority::kInfo, true));
  constexpr int kThreads = 4;
  constexpr int kLines = 100;
  std::string received;
  std::thread reader([&] {
    char buf[65536];
    ssize_t n;
    while ((n = ::read(out.fd[0], buf, sizeof buf)) > 0)
      received.append(buf, static_cast<size_t>(n));
  });
  std::vector<std::thread> writers;
  for (int t = 0; t < kThreads; ++t) {
    writers.emplace_back([&log, t] {
      const std::string body(20'000, static_cast<char>('a' + t));
      for (int i = 0; i < kLines; ++i) log.Warning(fmt::format("{} {} {}", t, i, body));
    });
  }
  for (auto& w : writers) w.join();
  out.Close(1);
  reader.join();

  int next[kThreads] = {};
  size_t lines = 0;
  size_t start = 0;
  while (start < received.size()) {
    const size_t end = received.find('\n', start);
    ASSERT_NE(end, std::string::npos) << "the output ends inside a line";
    const std::string line = received.substr(start, end - start);
    start = end + 1;
    ++lines;
    int t = -1;
    int i = -1;
    ASSERT_EQ(std::sscanf(line.c_str(), "<4>%d %d ", &t, &i), 2) << line.substr(0, 40);
    ASSERT_TRUE(t >= 0 && t < kThreads) << line.substr(0, 40);
    EXPECT_EQ(i, next[t]++) << "thread " << t << "'s lines out of order";
    const std::string want = fmt::format("<4>{} {} {}", t, i, std::string(20'000, 'a' + t));
    ASSERT_EQ(line, want) << "line " << lines << " is broken";
  }
  EXPECT_EQ(lines, static_cast<size_t>(kThreads * kLines));
}

TEST(LoggerTest, AJournalThatWentAwayDoesNotKillTheDaemon) {
  // journald restarted: its end of the stream is closed. A plain write would raise SIGPIPE and
  // end the process; the logger loses the line and goes on.
  FdPair journal(FdPair::kSocketPair);
  journal.Close(1);
  Logger log(On(journal.fd[0], Priority::kInfo, true));
  log.Error("lost");
  log.Error("lost too");
  SUCCEED() << "still running";
}

}  // namespace
