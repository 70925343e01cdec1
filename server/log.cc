#include "server/log.h"

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "core/base/error.h"

namespace ulysse::server {
namespace {

// The fields after "time" and "level": the pattern closes the object.
std::string Body(const std::string& event, const nlohmann::json& fields) {
  nlohmann::json j = fields.is_object() ? fields : nlohmann::json::object();
  j["event"] = event;
  std::string s = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return s.substr(1, s.size() - 2);  // without the braces
}

}  // namespace

void SetupJsonLogging(const std::string& level) {
  const auto l = spdlog::level::from_str(level);
  if (l == spdlog::level::off && level != "off") throw Error("--log-level: unknown level '" + level + "'");
  auto logger = spdlog::stderr_logger_mt("ulysse-server");
  logger->set_pattern(R"({"time":"%Y-%m-%dT%H:%M:%S.%fZ","level":"%l",%v})", spdlog::pattern_time_type::utc);
  logger->set_level(l);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

void LogInfo(const std::string& event, const nlohmann::json& fields) { spdlog::info("{}", Body(event, fields)); }
void LogWarn(const std::string& event, const nlohmann::json& fields) { spdlog::warn("{}", Body(event, fields)); }
void LogError(const std::string& event, const nlohmann::json& fields) { spdlog::error("{}", Body(event, fields)); }
void LogDebug(const std::string& event, const nlohmann::json& fields) {
  if (spdlog::should_log(spdlog::level::debug)) spdlog::debug("{}", Body(event, fields));
}

}  // namespace ulysse::server
