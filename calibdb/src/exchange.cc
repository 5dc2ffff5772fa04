#include "fdm/calibdb/exchange.h"

#include "fdm/common/utf8.h"

namespace fdm::calibdb {

Result<ExchangeFormat> ParseExchangeFormat(std::string_view text) {
  if (text == "json") return ExchangeFormat::kJson;
  if (text == "csv") return ExchangeFormat::kCsv;
  return Status::InvalidArgument("unknown format '" + std::string(text) + "' (use json or csv)");
}

Result<ExchangeDocument> ParseExchange(std::string_view text, std::string_view source) {
  const std::string_view body = SkipUtf8Bom(text);
  const size_t first = body.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && body[first] == '{') return ParseExchangeJson(text, source);
  return ParseExchangeCsv(text, source);
}

}  // namespace fdm::calibdb
