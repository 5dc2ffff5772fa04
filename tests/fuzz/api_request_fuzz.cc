// Fuzz target: the API's request path without sockets. The bytes go through Beast's request
// parser with the server's default limits (pipelined requests one after another), each parsed
// request through the conversion to the API's Request, the router (target split, query and
// percent decoding, matching, 404/405), handlers that echo their parameters, and the conversion
// back to the wire. Checks: every answer is one of the statuses the transport gives and carries
// JSON of the documented error shape; a matched parameter, encoded again, routes to the same
// decoded value; parse failures map to 400, 413 or 431.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <boost/asio/buffer.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>

#include "fdm/api/router.h"
#include "fdm/api/safe_name.h"
#include "fdm/api/server.h"
#include "fdm/api/url.h"
#include "fuzz_check.h"
#include "http_message.h"

namespace {

using namespace fdm::api;
namespace http = boost::beast::http;

Router MakeRouter() {
  Router router;
  auto echo = [](const Request& r) {
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [k, v] : r.path_params) params[k] = v;
    return Response::Json({{"params", params}, {"safe", IsSafeName(r.Param("id"))}});
  };
  FUZZ_CHECK(router.Add("GET", "/v1/jobs/{id}", echo).ok());
  FUZZ_CHECK(router.Add("DELETE", "/v1/jobs/{id}", echo).ok());
  FUZZ_CHECK(router.Add("GET", "/v1/jobs/{id}/files/{name}", echo).ok());
  FUZZ_CHECK(router
                 .Add("POST", "/v1/jobs",
                      [](const Request& r) {
                        auto body = r.Json();
                        if (!body) return Response::FromStatus(body.error());
                        return Response::Json({{"kind", body->type_name()}}, 201);
                      })
                 .ok());
  return router;
}

bool IsTransportStatus(int status) {
  for (int s : {200, 201, 400, 404, 405, 413, 431}) {
    if (s == status) return true;
  }
  return false;
}

// The response's wire form is JSON, and an error has {"error": {"code", "message"}}.
void CheckResponse(const Response& response) {
  FUZZ_CHECK(IsTransportStatus(response.status));
  const auto wire = fdm::api::internal::ToBeast(response, true);
  const auto parsed = nlohmann::json::parse(wire.body(), nullptr, false);
  FUZZ_CHECK(!parsed.is_discarded());
  if (response.status >= 400) {
    FUZZ_CHECK(parsed["error"]["code"].is_string());
    FUZZ_CHECK(parsed["error"]["message"].is_string());
  }
}

void CheckRequest(const Router& router, fdm::api::internal::BeastRequest&& message) {
  Request request = fdm::api::internal::FromBeast(std::move(message));
  const Response response = router.Dispatch(request, [](std::string_view) {});
  CheckResponse(response);
  if (const auto query = ParseQuery(SplitTarget(request.target).query)) {
    FUZZ_CHECK(query->size() <= kMaxQueryParams);
  }
  if (response.status != 200 || request.method != "GET" || request.path_params.size() != 1) return;
  // The decoded id, encoded again, comes back as the same id.
  const std::string id = std::string(request.Param("id"));
  Request again;
  again.method = "GET";
  again.target = "/v1/jobs/" + PercentEncode(id);
  const Response r2 = router.Dispatch(again, [](std::string_view) {});
  FUZZ_CHECK(r2.status == 200);
  FUZZ_CHECK(again.Param("id") == id);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const Router router = MakeRouter();
  const ServerLimits limits;
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  for (int requests = 0; requests < 16 && !rest.empty(); ++requests) {
    http::request_parser<http::string_body> parser;
    parser.header_limit(static_cast<uint32_t>(limits.max_header_bytes));
    parser.body_limit(limits.max_body_bytes);
    boost::beast::error_code ec;
    while (!rest.empty() && !parser.is_done()) {
      const size_t used = parser.put(boost::asio::buffer(rest.data(), rest.size()), ec);
      FUZZ_CHECK(used <= rest.size());
      rest.remove_prefix(used);
      if (ec == http::error::need_more) ec = {};  // all of it is given: nothing more comes
      if (ec || used == 0) break;
    }
    if (!parser.is_done() && !ec && parser.need_eof()) parser.put_eof(ec);
    if (ec) {
      const Response r =
          fdm::api::internal::ForParseError(ec, limits.max_header_bytes, limits.max_body_bytes);
      FUZZ_CHECK(r.status == 400 || r.status == 413 || r.status == 431);
      CheckResponse(r);
      return 0;
    }
    if (!parser.is_done()) return 0;  // a request cut short: the server would wait for more
    CheckRequest(router, parser.release());
  }
  return 0;
}
