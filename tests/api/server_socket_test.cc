// The socket file's life (mode, group, stale and live sockets, removal), TCP loopback with its
// token, and the client's errors when it cannot reach the server.
#include <grp.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include <boost/asio/ip/tcp.hpp>
#include "../support/fails_with.h"
#include "../support/value_or_fail.h"

#include "api_test_util.h"
#include "fdm/api/api_client.h"

namespace fdm::api {
namespace {

using fdm::testing::Contents;
using fdm::testing::TempDir;
using test_support::FailsWith;
using test_support::ValueOrFail;
using testing::RunningServer;

constexpr std::string_view kToken = "0123456789abcdef-token";

Router PingRouter() {
  Router router;
  EXPECT_TRUE(
      router.Add("GET", "/v1/ping",
                 [](const Request&) {
                   return Response::Json({{"pong", true}});
                 })
          .ok());
  return router;
}

ServerOptions At(const std::string& path) {
  ServerOptions o;
  o.unix_socket.path = path;
  o.log = [](std::string_view) {};
  return o;
}

// Leaves a socket file at `path` that nothing listens on, as a crashed server does.
void MakeStaleSocket(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.data(), path.size());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)), 0);
  ::close(fd);
}

TEST(ServerSocket, HasTheCallersModeAndGroup) {
  TempDir dir;
  ServerOptions options = At(dir.File("api.sock"));
  options.unix_socket.mode = 0640;
  // Root may give the socket any group; anyone else one of their own.
  const gid_t group = ::geteuid() == 0 ? 4242 : ::getegid();
  options.unix_socket.group = group;
  auto server = ValueOrFail(RunningServer::Start(PingRouter(), options), "start");
  struct stat st {};
  ASSERT_EQ(::stat(dir.File("api.sock").c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_EQ(st.st_gid, group);
}

TEST(ServerSocket, StaleSocketFileIsReplaced) {
  TempDir dir;
  const std::string path = dir.File("api.sock");
  MakeStaleSocket(path);
  std::vector<std::string> log;
  ServerOptions options = At(path);
  options.log = [&](std::string_view line) { log.emplace_back(line); };
  auto server = ValueOrFail(RunningServer::Start(PingRouter(), options), "start");
  ApiClient client = ApiClient::Unix(path);
  EXPECT_EQ(ValueOrFail(client.Get("/v1/ping"), "ping").status, 200);
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log[0], "replaced the stale socket " + path);
}

TEST(ServerSocket, LiveSocketIsNotStolen) {
  TempDir dir;
  const std::string path = dir.File("api.sock");
  auto first = ValueOrFail(RunningServer::Start(PingRouter(), At(path)), "first");
  boost::asio::io_context io;
  EXPECT_TRUE(FailsWith(Server::Start(io, PingRouter(), At(path)), StatusCode::kUnavailable,
                        "a server listens on " + path + " already"));
  ApiClient client = ApiClient::Unix(path);
  EXPECT_EQ(ValueOrFail(client.Get("/v1/ping"), "ping").status, 200);
}

TEST(ServerSocket, OtherFileAtThePathIsLeftAlone) {
  TempDir dir;
  const std::string path = dir.File("api.sock");
  std::ofstream(path) << "precious";
  boost::asio::io_context io;
  EXPECT_TRUE(FailsWith(Server::Start(io, PingRouter(), At(path)), StatusCode::kFailedPrecondition,
                        "exists and is not a socket"));
  EXPECT_EQ(Contents(path), "precious");
}

TEST(ServerSocket, PathTooLongIsRefused) {
  boost::asio::io_context io;
  EXPECT_TRUE(FailsWith(Server::Start(io, PingRouter(), At("/tmp/" + std::string(120, 'x'))),
                        StatusCode::kInvalidArgument, "has at most 107"));
}

TEST(ServerSocket, SocketFileIsRemovedOnStop) {
  TempDir dir;
  const std::string path = dir.File("api.sock");
  auto server = ValueOrFail(RunningServer::Start(PingRouter(), At(path)), "start");
  ASSERT_TRUE(std::filesystem::exists(path));
  ASSERT_TRUE(server->StopAndWait(std::chrono::seconds(1)));
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(ServerSocket, StopLeavesALaterServersSocketAlone) {
  TempDir dir;
  const std::string path = dir.File("api.sock");
  boost::asio::io_context io;
  auto first = ValueOrFail(Server::Start(io, PingRouter(), At(path)), "first");
  // Someone removed the file and another server took the path.
  std::filesystem::remove(path);
  auto second = ValueOrFail(RunningServer::Start(PingRouter(), At(path)), "second");
  first.reset();
  EXPECT_TRUE(std::filesystem::exists(path));
  ApiClient client = ApiClient::Unix(path);
  EXPECT_EQ(ValueOrFail(client.Get("/v1/ping"), "ping").status, 200);
}

TEST(ApiClientErrors, SaysTheDaemonIsNotRunningWhenTheSocketIsAbsentOrStale) {
  TempDir dir;
  const std::string path = dir.File("api.sock");
  ApiClient client = ApiClient::Unix(path);
  EXPECT_TRUE(FailsWith(client.Get("/v1/ping"), StatusCode::kUnavailable,
                        "fdmd is not running: no socket at " + path));
  MakeStaleSocket(path);
  EXPECT_TRUE(FailsWith(client.Get("/v1/ping"), StatusCode::kUnavailable,
                        "fdmd is not running: nothing listens on " + path));
}

TEST(ApiClientErrors, SaysPermissionIsDeniedNamingTheGroup) {
  TempDir dir;
  const std::string path = dir.File("api.sock");
  ServerOptions options = At(path);
  options.unix_socket.mode = 0600;
  auto server = ValueOrFail(RunningServer::Start(PingRouter(), options), "start");
  if (::geteuid() != 0) {
    std::filesystem::permissions(path, std::filesystem::perms::none);
    ApiClient client = ApiClient::Unix(path);
    EXPECT_TRUE(FailsWith(client.Get("/v1/ping"), StatusCode::kFailedPrecondition,
                          "permission denied on the socket " + path));
    return;
  }
  // Root passes every permission check: a child that became "nobody" tries instead.
  std::filesystem::permissions(
      dir.path(), std::filesystem::perms::owner_all | std::filesystem::perms::others_exec);
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fds[0]);
    std::string message = "setuid failed";
    if (::setgid(65534) == 0 && ::setuid(65534) == 0) {
      ApiClient client = ApiClient::Unix(path);
      Result<ClientResponse> r = client.Get("/v1/ping");
      message = r ? "connected" : r.error().ToString();
    }
    (void)!::write(pipe_fds[1], message.data(), message.size());
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  std::string message;
  char buf[512];
  ssize_t n;
  while ((n = ::read(pipe_fds[0], buf, sizeof(buf))) > 0)
    message.append(buf, static_cast<size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_NE(message.find("permission denied on the socket " + path), std::string::npos) << message;
  EXPECT_NE(message.find("mode 0600"), std::string::npos) << message;
  EXPECT_NE(message.find("run as a member of the group"), std::string::npos) << message;
}

TEST(ServerTcp, EveryRequestNeedsTheBearerToken) {
  TempDir dir;
  ServerOptions options = At(dir.File("api.sock"));
  options.tcp = TcpOptions{"127.0.0.1", 0, std::string(kToken)};
  auto server = ValueOrFail(RunningServer::Start(PingRouter(), options), "start");
  const uint16_t port = server->server().tcp_port();
  ASSERT_NE(port, 0);
  ApiClient good = ApiClient::Tcp("127.0.0.1", port, std::string(kToken));
  EXPECT_EQ(ValueOrFail(good.Get("/v1/ping"), "good").status, 200);
  for (const std::string& token : {std::string(), std::string("wrong"), std::string(kToken) + "x",
                                   std::string(kToken.substr(1))}) {
    ApiClient bad = ApiClient::Tcp("127.0.0.1", port, token);
    const ClientResponse r = ValueOrFail(bad.Get("/v1/ping"), "bad");
    EXPECT_EQ(r.status, 401) << token;
    EXPECT_EQ(r.Header("WWW-Authenticate"), "Bearer");
    EXPECT_EQ(ValueOrFail(r.Json(), "json")["error"]["code"], "unauthorized");
  }
  // The Unix socket needs no token: its permissions are the access control.
  ApiClient local = ApiClient::Unix(dir.File("api.sock"));
  EXPECT_EQ(ValueOrFail(local.Get("/v1/ping"), "unix").status, 200);
}

TEST(ServerTcp, ServesOnIpv6LoopbackToo) {
  TempDir dir;
  ServerOptions options = At(dir.File("api.sock"));
  options.tcp = TcpOptions{"::1", 0, std::string(kToken)};
  Result<std::unique_ptr<RunningServer>> server = RunningServer::Start(PingRouter(), options);
  if (!server) GTEST_SKIP() << "no IPv6 loopback here: " << server.error().ToString();
  ApiClient client = ApiClient::Tcp("::1", (*server)->server().tcp_port(), std::string(kToken));
  EXPECT_EQ(ValueOrFail(client.Get("/v1/ping"), "ping").status, 200);
}

TEST(ServerTcp, RefusesNonLoopbackAddressesAndShortTokens) {
  TempDir dir;
  boost::asio::io_context io;
  for (const char* address : {"0.0.0.0", "::", "192.0.2.1"}) {
    ServerOptions options = At(dir.File("api.sock"));
    options.tcp = TcpOptions{address, 0, std::string(kToken)};
    EXPECT_TRUE(FailsWith(Server::Start(io, PingRouter(), options), StatusCode::kInvalidArgument,
                          "TCP is for loopback only"))
        << address;
  }
  ServerOptions options = At(dir.File("api.sock"));
  options.tcp = TcpOptions{"127.0.0.1", 0, "short"};
  EXPECT_TRUE(FailsWith(Server::Start(io, PingRouter(), options), StatusCode::kInvalidArgument,
                        "at least 16"));
  options.tcp = TcpOptions{"localhost", 0, std::string(kToken)};
  EXPECT_TRUE(FailsWith(Server::Start(io, PingRouter(), options), StatusCode::kInvalidArgument,
                        "'localhost' is not an IP address"));
  EXPECT_FALSE(std::filesystem::exists(dir.File("api.sock")));
}

TEST(ApiClientErrors, TcpWithNothingListeningSaysNotRunning) {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  const uint16_t port = a.local_endpoint().port();
  a.close();
  ApiClient client = ApiClient::Tcp("127.0.0.1", port, std::string(kToken));
  EXPECT_TRUE(FailsWith(client.Get("/v1/ping"), StatusCode::kUnavailable,
                        "fdmd is not running: nothing listens on 127.0.0.1 port"));
}

}  // namespace
}  // namespace fdm::api
