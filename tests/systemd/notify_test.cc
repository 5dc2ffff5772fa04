// The notification protocol on a real datagram socket: the test binds one, names it in
// NOTIFY_SOCKET as systemd does, and reads what each call sends, with the sender's credentials.
#include "fdm/systemd/notify.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "fails_with.h"
#include "temp_dir.h"

namespace {

using fdm::StatusCode;
using fdm::test_support::FailsWith;
using fdm::testing::TempDir;
namespace sd = fdm::systemd;

// A datagram received, and the process that sent it (SO_PASSCRED).
struct Datagram {
  std::string text;
  pid_t pid = 0;
};

// The service manager's end: a datagram socket bound at `name` (a path, or "@name" for the
// abstract namespace) and named in NOTIFY_SOCKET for the test's life.
class ManagerSocket {
 public:
  explicit ManagerSocket(const std::string& name) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (name.size() >= sizeof addr.sun_path) {
      ADD_FAILURE() << "socket name too long: " << name;
      return;
    }
    std::memcpy(addr.sun_path, name.data(), name.size());
    socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
    if (name[0] == '@') {
      addr.sun_path[0] = '\0';  // abstract: no file, no terminating NUL
    } else {
      ++len;
    }
    const int on = 1;
    if (::setsockopt(fd_, SOL_SOCKET, SO_PASSCRED, &on, sizeof on) != 0 ||
        ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), len) != 0) {
      ADD_FAILURE() << "cannot bind " << name << ": " << std::strerror(errno);
    }
    ::setenv("NOTIFY_SOCKET", name.c_str(), 1);
  }
  ~ManagerSocket() {
    ::unsetenv("NOTIFY_SOCKET");
    ::close(fd_);
  }
  ManagerSocket(const ManagerSocket&) = delete;
  ManagerSocket& operator=(const ManagerSocket&) = delete;

  // The next datagram, or none when nothing arrives within `timeout_ms`.
  std::optional<Datagram> Receive(int timeout_ms = 2000) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) != 1) return std::nullopt;
    char buf[8192];
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(ucred))];
    iovec iov{buf, sizeof buf};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, 0);
    if (n < 0) {
      ADD_FAILURE() << "recvmsg: " << std::strerror(errno);
      return std::nullopt;
    }
    Datagram d{std::string(buf, static_cast<size_t>(n)), 0};
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_CREDENTIALS) {
        ucred cred{};
        std::memcpy(&cred, CMSG_DATA(c), sizeof cred);
        d.pid = cred.pid;
      }
    }
    return d;
  }

  // The text of the next datagram ("" and a failure when none arrives).
  std::string Text() {
    std::optional<Datagram> d = Receive();
    if (!d) {
      ADD_FAILURE() << "no datagram arrived";
      return "";
    }
    return d->text;
  }

 private:
  int fd_ = -1;
};

uint64_t MonotonicUsec() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<uint64_t>(now.tv_sec) * 1'000'000 + static_cast<uint64_t>(now.tv_nsec) / 1'000;
}

TEST(NotifyTest, EachCallSendsItsAssignment) {
  TempDir dir;
  ManagerSocket manager(dir.File("notify"));
  EXPECT_TRUE(sd::NotifyEnabled());
  ASSERT_TRUE(sd::NotifyReady().ok());
  EXPECT_EQ(manager.Text(), "READY=1");
  ASSERT_TRUE(sd::NotifyStopping().ok());
  EXPECT_EQ(manager.Text(), "STOPPING=1");
  ASSERT_TRUE(sd::NotifyWatchdog().ok());
  EXPECT_EQ(manager.Text(), "WATCHDOG=1");
  ASSERT_TRUE(sd::NotifyStatus("serving 2 machines").ok());
  EXPECT_EQ(manager.Text(), "STATUS=serving 2 machines");
  ASSERT_TRUE(sd::NotifyExtendTimeout(std::chrono::seconds(90)).ok());
  EXPECT_EQ(manager.Text(), "EXTEND_TIMEOUT_USEC=90000000");
}

TEST(NotifyTest, StatusGoesInTheSameDatagram) {
  TempDir dir;
  ManagerSocket manager(dir.File("notify"));
  ASSERT_TRUE(sd::NotifyReady("serving 2 machines").ok());
  EXPECT_EQ(manager.Text(), "READY=1\nSTATUS=serving 2 machines");
  ASSERT_TRUE(sd::NotifyStopping("pausing p400 at a safe point").ok());
  EXPECT_EQ(manager.Text(), "STOPPING=1\nSTATUS=pausing p400 at a safe point");
}

TEST(NotifyTest, ReloadingCarriesTheMonotonicTimeOfTheReload) {
  TempDir dir;
  ManagerSocket manager(dir.File("notify"));
  const uint64_t before = MonotonicUsec();
  ASSERT_TRUE(sd::NotifyReloading("reading /etc/fdmd/fdmd.conf").ok());
  const uint64_t after = MonotonicUsec();
  const std::string text = manager.Text();
  const std::string head = "RELOADING=1\nMONOTONIC_USEC=";
  ASSERT_EQ(text.substr(0, head.size()), head) << text;
  const size_t end = text.find('\n', head.size());
  ASSERT_NE(end, std::string::npos) << text;
  const uint64_t usec = std::stoull(text.substr(head.size(), end - head.size()));
  EXPECT_GE(usec, before);
  EXPECT_LE(usec, after);
  EXPECT_EQ(text.substr(end), "\nSTATUS=reading /etc/fdmd/fdmd.conf");
}

TEST(NotifyTest, NewlinesInAStatusCannotAddAssignments) {
  TempDir dir;
  ManagerSocket manager(dir.File("notify"));
  ASSERT_TRUE(sd::NotifyStatus("job 'x\nREADY=1' failed").ok());
  EXPECT_EQ(manager.Text(), "STATUS=job 'x READY=1' failed");
  ASSERT_TRUE(sd::NotifyStatus(std::string_view("a\0b", 3)).ok());
  EXPECT_EQ(manager.Text(), "STATUS=a b");
}

TEST(NotifyTest, LongStatusIsCutOnACharacterBoundary) {
  TempDir dir;
  ManagerSocket manager(dir.File("notify"));
  // 1023 bytes of ASCII, then two-byte characters: the one across byte 1024 is left out whole.
  const std::string status = std::string(sd::kMaxStatusBytes - 1, 'a') + "\u00e9\u00e9\u00e9";
  ASSERT_TRUE(sd::NotifyStatus(status).ok());
  EXPECT_EQ(manager.Text(), "STATUS=" + std::string(sd::kMaxStatusBytes - 1, 'a'));
  const std::string even = std::string(sd::kMaxStatusBytes - 2, 'a') + "\u00e9\u00e9";
  ASSERT_TRUE(sd::NotifyStatus(even).ok());
  EXPECT_EQ(manager.Text(), "STATUS=" + std::string(sd::kMaxStatusBytes - 2, 'a') + "\u00e9");
}

TEST(NotifyTest, AbstractSocketsWork) {
  ManagerSocket manager("@fdm-notify-test-" + std::to_string(::getpid()));
  ASSERT_TRUE(sd::NotifyReady().ok());
  EXPECT_EQ(manager.Text(), "READY=1");
}

TEST(NotifyTest, AnotherThreadSendsWithTheMainProcessId) {
  // NotifyAccess=main accepts datagrams whose credentials name the main process.
  TempDir dir;
  ManagerSocket manager(dir.File("notify"));
  fdm::Status status;
  std::thread([&] { status = sd::NotifyWatchdog(); }).join();
  ASSERT_TRUE(status.ok()) << status.message();
  std::optional<Datagram> d = manager.Receive();
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->text, "WATCHDOG=1");
  EXPECT_EQ(d->pid, ::getpid());
}

TEST(NotifyTest, WithoutNotifySocketNothingIsSent) {
  TempDir dir;
  ManagerSocket manager(dir.File("notify"));
  ::unsetenv("NOTIFY_SOCKET");
  EXPECT_FALSE(sd::NotifyEnabled());
  EXPECT_TRUE(sd::NotifyReady("x").ok());
  EXPECT_TRUE(sd::NotifyReloading().ok());
  EXPECT_TRUE(sd::NotifyStopping().ok());
  EXPECT_TRUE(sd::NotifyStatus("x").ok());
  EXPECT_TRUE(sd::NotifyWatchdog().ok());
  EXPECT_TRUE(sd::NotifyExtendTimeout(std::chrono::seconds(1)).ok());
  EXPECT_FALSE(manager.Receive(100).has_value());
}

TEST(NotifyTest, AnAbsentSocketIsAnErrorNamingIt) {
  TempDir dir;
  const std::string absent = dir.File("absent");
  ::setenv("NOTIFY_SOCKET", absent.c_str(), 1);
  const fdm::Status status = sd::NotifyReady();
  ::unsetenv("NOTIFY_SOCKET");
  EXPECT_TRUE(FailsWith(status, StatusCode::kIoError, "NOTIFY_SOCKET=" + absent + ": "));
}

}  // namespace
