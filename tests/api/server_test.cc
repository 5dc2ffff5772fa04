// Requests through a real server on a Unix socket with the real client: routes, parameters,
// bodies, and every error the transport gives itself.
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../support/value_or_fail.h"
#include "api_test_util.h"
#include "fdm/api/api_client.h"
#include "fdm/api/safe_name.h"

namespace fdm::api {
namespace {

using fdm::testing::TempDir;
using test_support::ValueOrFail;
using testing::Exchange;
using testing::RunningServer;

// The routes most tests use: echo of parameters, a JSON echo, a file lookup that validates its
// name, and a handler that throws.
Router TestRouter() {
  Router router;
  EXPECT_TRUE(router
                  .Add("GET", "/v1/jobs/{id}",
                       [](const Request& r) {
                         nlohmann::json query = nlohmann::json::array();
                         for (const auto& [k, v] : r.query) query.push_back({k, v});
                         return Response::Json({{"id", r.Param("id")}, {"query", query}});
                       })
                  .ok());
  EXPECT_TRUE(router
                  .Add("POST", "/v1/jobs",
                       [](const Request& r) {
                         Result<nlohmann::json> body = r.Json();
                         if (!body) return Response::FromStatus(body.error());
                         return Response::Json({{"received", *body}}, 201);
                       })
                  .ok());
  EXPECT_TRUE(router
                  .Add("GET", "/v1/files/{name}",
                       [](const Request& r) {
                         if (!IsSafeName(r.Param("name"))) {
                           return Response::Error(
                               400, "bad_name", "not a file name: " + std::string(r.Param("name")));
                         }
                         return Response::Json({{"file", r.Param("name")}});
                       })
                  .ok());
  EXPECT_TRUE(router
                  .Add("GET", "/v1/boom",
                       [](const Request&) -> Response { throw std::runtime_error("kaboom"); })
                  .ok());
  return router;
}

class ServerTest : public ::testing::Test {
 protected:
  void StartServer(ServerLimits limits = {}) {
    ServerOptions options;
    options.unix_socket.path = dir_.File("api.sock");
    options.limits = limits;
    options.log = [this](std::string_view line) { log_.emplace_back(line); };
    server_ = ValueOrFail(RunningServer::Start(TestRouter(), options), "start");
  }
  std::string socket() const { return dir_.File("api.sock"); }
  ApiClient Client() { return ApiClient::Unix(socket()); }

  TempDir dir_;
  std::vector<std::string> log_;
  std::unique_ptr<RunningServer> server_;
};

TEST_F(ServerTest, RoutesPassDecodedPathAndQueryParameters) {
  StartServer();
  ApiClient client = Client();
  const ClientResponse r =
      ValueOrFail(client.Get("/v1/jobs/job%2042?state=done&name=a+b%26c"), "get");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "application/json");
  const nlohmann::json body = ValueOrFail(r.Json(), "json");
  EXPECT_EQ(body["id"], "job 42");
  EXPECT_EQ(body["query"], nlohmann::json::parse(R"([["state","done"],["name","a b&c"]])"));
}

TEST_F(ServerTest, JsonBodyReachesTheHandler) {
  StartServer();
  ApiClient client = Client();
  const ClientResponse r =
      ValueOrFail(client.Request("POST", "/v1/jobs", nlohmann::json{{"part", "a.stl"}}), "post");
  EXPECT_EQ(r.status, 201);
  EXPECT_EQ(ValueOrFail(r.Json(), "json")["received"]["part"], "a.stl");
}

TEST_F(ServerTest, UnknownPathIs404WithTheErrorShape) {
  StartServer();
  ApiClient client = Client();
  const ClientResponse r = ValueOrFail(client.Get("/v1/nothing/here"), "get");
  EXPECT_EQ(r.status, 404);
  const nlohmann::json body = ValueOrFail(r.Json(), "json");
  EXPECT_EQ(body["error"]["code"], "not_found");
  EXPECT_EQ(body["error"]["message"], "no route for GET /v1/nothing/here");
  EXPECT_EQ(r.ErrorText(), "not_found: no route for GET /v1/nothing/here");
}

TEST_F(ServerTest, WrongMethodIs405WithAllow) {
  StartServer();
  ApiClient client = Client();
  const ClientResponse r = ValueOrFail(client.Request("DELETE", "/v1/jobs"), "delete");
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.Header("allow"), "POST");
  EXPECT_EQ(ValueOrFail(r.Json(), "json")["error"]["code"], "method_not_allowed");
}

TEST_F(ServerTest, MalformedJsonIs400NamingThePosition) {
  StartServer();
  ApiClient client = Client();
  const ClientResponse r = ValueOrFail(
      client.RequestBytes("POST", "/v1/jobs", "{\"part\": \"a\",\n  }", "application/json"),
      "post");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.ErrorText().find("bad_request: malformed JSON at line 2, column 3 (byte 16)"),
            std::string::npos)
      << r.ErrorText();
}

TEST_F(ServerTest, TraversalInParametersReachesTheHandlerDecoded) {
  StartServer();
  ApiClient client = Client();
  ClientResponse r = ValueOrFail(client.Get("/v1/files/..%2F..%2Fetc%2Fpasswd"), "get");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.ErrorText(), "bad_name: not a file name: ../../etc/passwd");
  r = ValueOrFail(client.Get("/v1/files/.."), "get dots");
  EXPECT_EQ(r.ErrorText(), "bad_name: not a file name: ..");
  r = ValueOrFail(client.Get("/v1/files/a%00b"), "get nul");
  EXPECT_EQ(r.status, 400);
  // "/v1/files/../x" is four segments, not a file: no route, and nothing is normalised.
  EXPECT_EQ(ValueOrFail(client.Get("/v1/files/../x"), "get").status, 404);
  r = ValueOrFail(client.Get("/v1/files/part-1.stl"), "get good");
  EXPECT_EQ(r.status, 200);
}

TEST_F(ServerTest, HandlerExceptionIs500AndTheServerGoesOn) {
  StartServer();
  ApiClient client = Client();
  const ClientResponse r = ValueOrFail(client.Get("/v1/boom"), "boom");
  EXPECT_EQ(r.status, 500);
  EXPECT_NE(r.ErrorText().find("internal: the handler of GET /v1/boom failed: kaboom"),
            std::string::npos);
  EXPECT_EQ(ValueOrFail(client.Get("/v1/jobs/1"), "after").status, 200);
}

TEST_F(ServerTest, ImpossibleStatusOrHeaderFromAHandlerIs500) {
  Router router;
  ASSERT_TRUE(
      router.Add("GET", "/v1/status", [](const Request&) { return Response::Json({}, 1000); })
          .ok());
  ASSERT_TRUE(router
                  .Add("GET", "/v1/header",
                       [](const Request&) {
                         Response r = Response::Json({});
                         r.headers.emplace_back("X-Split", "a\r\nSet-Cookie: b");
                         return r;
                       })
                  .ok());
  ServerOptions options;
  options.unix_socket.path = socket();
  server_ = ValueOrFail(RunningServer::Start(std::move(router), options), "start");
  ApiClient client = Client();
  ClientResponse r = ValueOrFail(client.Get("/v1/status"), "status");
  EXPECT_EQ(r.status, 500);
  EXPECT_NE(r.ErrorText().find("status 1000, which is not an HTTP status"), std::string::npos);
  r = ValueOrFail(client.Get("/v1/header"), "header");
  EXPECT_EQ(r.status, 500);
  EXPECT_EQ(r.Header("Set-Cookie"), "");
  EXPECT_NE(r.ErrorText().find("invalid header 'X-Split'"), std::string::npos);
}

TEST_F(ServerTest, OversizedUploadIs413BeforeItIsReadWhole) {
  ServerLimits limits;
  limits.max_body_bytes = 1024;
  StartServer(limits);
  // Announces a gigabyte and sends ten bytes of it: the answer comes from the header alone.
  const std::string answer =
      Exchange(socket(),
               "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: 1000000000\r\n\r\n0123456789");
  EXPECT_EQ(answer.rfind("HTTP/1.1 413", 0), 0u) << answer;
  EXPECT_NE(answer.find("\"code\":\"payload_too_large\""), std::string::npos) << answer;
  EXPECT_NE(answer.find("the request body of 1000000000 bytes (953.7 MiB) is over the limit of "
                        "1024 bytes (0.0 MiB)"),
            std::string::npos)
      << answer;
  // The client sees it too, for a body just over the limit.
  ApiClient client = Client();
  const ClientResponse r = ValueOrFail(
      client.RequestBytes("POST", "/v1/jobs", std::string(1025, 'x'), "application/json"), "post");
  EXPECT_EQ(r.status, 413);
  EXPECT_EQ(r.ErrorText(),
            "payload_too_large: the request body of 1025 bytes (0.0 MiB) is over the limit of 1024 "
            "bytes (0.0 MiB)");
}

TEST_F(ServerTest, ExpectContinueIsAnsweredBeforeTheBody) {
  StartServer();
  const int fd = testing::RawConnect(socket());
  ASSERT_GE(fd, 0);
  ASSERT_TRUE(testing::SendAll(fd,
                               "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nExpect: 100-continue\r\n"
                               "Content-Length: 8\r\n\r\n"));
  const std::string go_on = testing::ReadFor(fd, std::chrono::seconds(5), "\r\n\r\n");
  EXPECT_EQ(go_on, "HTTP/1.1 100 Continue\r\n\r\n");
  ASSERT_TRUE(testing::SendAll(fd, "[1,2,3]\n"));
  const std::string answer = testing::ReadFor(fd, std::chrono::seconds(5), "}\n");
  ::close(fd);
  EXPECT_EQ(answer.rfind("HTTP/1.1 201", 0), 0u) << answer;
  EXPECT_NE(answer.find("{\"received\":[1,2,3]}"), std::string::npos) << answer;
}

TEST_F(ServerTest, ChunkedUploadOverTheLimitIs413) {
  ServerLimits limits;
  limits.max_body_bytes = 100;
  StartServer(limits);
  const std::string answer = Exchange(
      socket(), "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n80\r\n" +
                    std::string(128, 'a') + "\r\n");
  EXPECT_EQ(answer.rfind("HTTP/1.1 413", 0), 0u) << answer;
}

TEST_F(ServerTest, HeadersOverTheLimitAre431AndGarbageIs400) {
  ServerLimits limits;
  limits.max_header_bytes = 512;
  StartServer(limits);
  std::string answer = Exchange(
      socket(), "GET /v1/jobs/1 HTTP/1.1\r\nX-Big: " + std::string(1000, 'b') + "\r\n\r\n");
  EXPECT_EQ(answer.rfind("HTTP/1.1 431", 0), 0u) << answer;
  answer = Exchange(socket(), "NOT HTTP AT ALL\r\n\r\n");
  EXPECT_EQ(answer.rfind("HTTP/1.1 400", 0), 0u) << answer;
  EXPECT_NE(answer.find("malformed HTTP request"), std::string::npos) << answer;
}

TEST_F(ServerTest, KeepAliveServesSeveralRequestsOnOneConnection) {
  StartServer();
  ApiClient client = Client();
  for (int i = 0; i < 5; ++i) {
    const ClientResponse r = ValueOrFail(client.Get("/v1/jobs/" + std::to_string(i)), "get");
    EXPECT_EQ(ValueOrFail(r.Json(), "json")["id"], std::to_string(i));
  }
  EXPECT_EQ(server_->server().stats().connections_accepted, 1u);
  EXPECT_EQ(server_->server().stats().requests, 5u);
}

TEST_F(ServerTest, PipelinedRequestsAreAnsweredInOrder) {
  StartServer();
  const std::string answer =
      Exchange(socket(),
               "GET /v1/jobs/a HTTP/1.1\r\nHost: x\r\n\r\nGET /v1/jobs/b HTTP/1.1\r\n"
               "Host: x\r\nConnection: close\r\n\r\n");
  const size_t a = answer.find("\"id\":\"a\"");
  const size_t b = answer.find("\"id\":\"b\"");
  ASSERT_NE(a, std::string::npos) << answer;
  ASSERT_NE(b, std::string::npos) << answer;
  EXPECT_LT(a, b);
}

TEST_F(ServerTest, IdleConnectionIsClosedAndTheClientReconnects) {
  ServerLimits limits;
  limits.idle_timeout = std::chrono::milliseconds(100);
  StartServer(limits);
  ApiClient client = Client();
  EXPECT_EQ(ValueOrFail(client.Get("/v1/jobs/1"), "first").status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_EQ(server_->server().stats().connections_open, 0u);
  EXPECT_EQ(ValueOrFail(client.Get("/v1/jobs/2"), "second").status, 200);
  EXPECT_EQ(server_->server().stats().connections_accepted, 2u);
}

TEST_F(ServerTest, SlowRequestIsCutAtTheRequestTimeout) {
  ServerLimits limits;
  limits.request_timeout = std::chrono::milliseconds(200);
  StartServer(limits);
  const auto start = std::chrono::steady_clock::now();
  // The request line and half a header, and never the rest.
  const std::string answer = Exchange(socket(), "GET /v1/jobs/1 HTTP/1.1\r\nHost:");
  EXPECT_EQ(answer, "");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
}

TEST_F(ServerTest, ConcurrentClientsAllGetTheirOwnAnswers) {
  ServerOptions options;
  options.unix_socket.path = dir_.File("api.sock");
  server_ = ValueOrFail(RunningServer::Start(TestRouter(), options, /*threads=*/2), "start");
  std::atomic<int> good{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      ApiClient client = Client();
      for (int i = 0; i < 25; ++i) {
        const std::string id = std::to_string(t) + "-" + std::to_string(i);
        Result<ClientResponse> r = client.Get("/v1/jobs/" + id);
        if (r && r->status == 200 && (*r->Json())["id"] == id) ++good;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(good.load(), 200);
  EXPECT_EQ(server_->server().stats().connections_accepted, 8u);
}

TEST_F(ServerTest, ConnectionsOverTheLimitGet503) {
  ServerLimits limits;
  limits.max_connections = 2;
  StartServer(limits);
  ApiClient a = Client();
  ApiClient b = Client();
  ASSERT_EQ(ValueOrFail(a.Get("/v1/jobs/1"), "a").status, 200);
  ASSERT_EQ(ValueOrFail(b.Get("/v1/jobs/1"), "b").status, 200);
  ApiClient c = Client();
  const ClientResponse r = ValueOrFail(c.Get("/v1/jobs/1"), "c");
  EXPECT_EQ(r.status, 503);
  EXPECT_EQ(r.ErrorText(), "too_many_connections: the server has 2 connections open already");
  EXPECT_EQ(server_->server().stats().connections_refused, 1u);
}

}  // namespace
}  // namespace fdm::api
