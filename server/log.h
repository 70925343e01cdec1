#pragma once
// Structured JSON logs on stderr (spdlog): one object per line,
// {"time": ..., "level": ..., "event": ..., <fields>}. Never log tokens.
#include <string>

#include <nlohmann/json.hpp>

namespace ulysse::server {

// "trace" .. "error"; throws ulysse::Error on an unknown level.
void SetupJsonLogging(const std::string& level);
void LogInfo(const std::string& event, const nlohmann::json& fields = nlohmann::json::object());
void LogWarn(const std::string& event, const nlohmann::json& fields = nlohmann::json::object());
void LogError(const std::string& event, const nlohmann::json& fields = nlohmann::json::object());
void LogDebug(const std::string& event, const nlohmann::json& fields = nlohmann::json::object());

}  // namespace ulysse::server
