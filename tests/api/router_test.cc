#include "fdm/api/router.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/fails_with.h"

namespace fdm::api {
namespace {

using test_support::FailsWith;

Handler Echo(std::string name) {
  return [name](const Request& r) {
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [k, v] : r.path_params) params[k] = v;
    return Response::Json({{"route", name}, {"params", params}});
  };
}

Response Send(const Router& router, std::string method, std::string target) {
  Request r;
  r.method = std::move(method);
  r.target = std::move(target);
  return router.Dispatch(r);
}

TEST(Router, RefusesPatternsWithoutAVersionOrWithBadParameters) {
  Router router;
  EXPECT_TRUE(FailsWith(router.Add("GET", "/jobs", Echo("a")), StatusCode::kInvalidArgument,
                        "must start with a version"));
  EXPECT_TRUE(FailsWith(router.Add("GET", "/v1", Echo("a")), StatusCode::kInvalidArgument,
                        "must start with a version"));
  EXPECT_TRUE(FailsWith(router.Add("GET", "/v1//jobs", Echo("a")), StatusCode::kInvalidArgument,
                        "empty segment"));
  EXPECT_TRUE(FailsWith(router.Add("GET", "/v1/jobs/{Id}", Echo("a")), StatusCode::kInvalidArgument,
                        "parameter '{Id}'"));
  EXPECT_TRUE(FailsWith(router.Add("GET", "/v1/{id}/x/{id}", Echo("a")),
                        StatusCode::kInvalidArgument, "names parameter 'id' twice"));
  EXPECT_TRUE(FailsWith(router.Add("get", "/v1/jobs", Echo("a")), StatusCode::kInvalidArgument,
                        "not an upper-case word"));
  EXPECT_EQ(router.size(), 0u);
}

TEST(Router, RefusesTheSameMethodAndShapeTwice) {
  Router router;
  ASSERT_TRUE(router.Add("GET", "/v1/jobs/{id}", Echo("a")).ok());
  EXPECT_TRUE(FailsWith(router.Add("GET", "/v1/jobs/{name}", Echo("b")),
                        StatusCode::kInvalidArgument, "registered already as GET /v1/jobs/{id}"));
  EXPECT_TRUE(router.Add("DELETE", "/v1/jobs/{id}", Echo("c")).ok());
}

TEST(Router, MatchesParametersDecodedAndPrefersLiteralSegments) {
  Router router;
  ASSERT_TRUE(router.Add("GET", "/v1/jobs/{id}", Echo("job")).ok());
  ASSERT_TRUE(router.Add("GET", "/v1/jobs/summary", Echo("summary")).ok());
  ASSERT_TRUE(router.Add("GET", "/v2/jobs/{id}/events/{n}", Echo("v2")).ok());
  Response r = Send(router, "GET", "/v1/jobs/a%20b?x=1");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body["route"], "job");
  EXPECT_EQ(r.body["params"]["id"], "a b");
  EXPECT_EQ(Send(router, "GET", "/v1/jobs/summary").body["route"], "summary");
  r = Send(router, "GET", "/v2/jobs/7/events/3");
  EXPECT_EQ(r.body["params"], (nlohmann::json{{"id", "7"}, {"n", "3"}}));
}

TEST(Router, UnknownPathIs404AndEmptyParameterDoesNotMatch) {
  Router router;
  ASSERT_TRUE(router.Add("GET", "/v1/jobs/{id}", Echo("job")).ok());
  for (const char* target : {"/v1/nope", "/v1/jobs/", "/v1/jobs", "/v2/jobs/1", "jobs", ""}) {
    const Response r = Send(router, "GET", target);
    EXPECT_EQ(r.status, 404) << target;
    EXPECT_EQ(r.body["error"]["code"], "not_found") << target;
  }
}

TEST(Router, WrongMethodIs405ListingTheAllowedOnes) {
  Router router;
  ASSERT_TRUE(router.Add("GET", "/v1/jobs/{id}", Echo("a")).ok());
  ASSERT_TRUE(router.Add("DELETE", "/v1/jobs/{id}", Echo("b")).ok());
  const Response r = Send(router, "PUT", "/v1/jobs/1");
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.body["error"]["code"], "method_not_allowed");
  ASSERT_EQ(r.headers.size(), 1u);
  EXPECT_EQ(r.headers[0].first, "Allow");
  EXPECT_EQ(r.headers[0].second, "DELETE, GET");
}

TEST(Router, BadEscapeInPathOrQueryIs400) {
  Router router;
  ASSERT_TRUE(router.Add("GET", "/v1/jobs/{id}", Echo("a")).ok());
  Response r = Send(router, "GET", "/v1/jobs/%zz");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body["error"]["message"].get<std::string>().find("path: bad percent escape"),
            std::string::npos);
  r = Send(router, "GET", "/v1/jobs/1?state=%");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.body["error"]["code"], "bad_request");
}

TEST(Router, HandlerExceptionIs500AndIsLogged) {
  Router router;
  ASSERT_TRUE(router
                  .Add("POST", "/v1/boom",
                       [](const Request&) -> Response { throw std::runtime_error("disk on fire"); })
                  .ok());
  std::vector<std::string> logged;
  Request req;
  req.method = "POST";
  req.target = "/v1/boom";
  const Response r =
      router.Dispatch(req, [&](std::string_view line) { logged.emplace_back(line); });
  EXPECT_EQ(r.status, 500);
  EXPECT_EQ(r.body["error"]["code"], "internal");
  EXPECT_NE(r.body["error"]["message"].get<std::string>().find("disk on fire"), std::string::npos);
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_NE(logged[0].find("POST /v1/boom threw: disk on fire"), std::string::npos);
}

TEST(Response, FromStatusMapsCodesToTheDocumentedShape) {
  const Response r = Response::FromStatus(Status::NotFound("no job 7"));
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.body, (nlohmann::json{{"error", {{"code", "not_found"}, {"message", "no job 7"}}}}));
  EXPECT_EQ(Response::FromStatus(Status::DataError("x")).status, 400);
  EXPECT_EQ(Response::FromStatus(Status::FailedPrecondition("x")).status, 409);
  EXPECT_EQ(Response::FromStatus(Status::Unavailable("x")).status, 503);
  EXPECT_EQ(Response::FromStatus(Status::Internal("x")).status, 500);
}

}  // namespace
}  // namespace fdm::api
