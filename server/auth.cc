#include "server/auth.h"

#include <set>

#include "core/base/error.h"
#include "core/io/yaml_util.h"

namespace ulysse::server {

const char* ToString(Role role) {
  switch (role) {
    case Role::kRobot: return "robot";
    case Role::kOperator: return "operator";
    case Role::kAdmin: return "admin";
  }
  return "?";
}

const char* ToString(Action action) {
  switch (action) {
    case Action::kUploadModel: return "UploadModel";
    case Action::kGetModel: return "GetModel";
    case Action::kCreateSession: return "CreateSession";
    case Action::kGetSession: return "GetSession";
    case Action::kListSessions: return "ListSessions";
    case Action::kDeleteSession: return "DeleteSession";
    case Action::kResetPose: return "ResetPose";
    case Action::kGetOverlay: return "GetOverlay";
    case Action::kLocalize: return "Localize";
  }
  return "?";
}

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  // Runs over the longer length whatever the content.
  const size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

Authenticator Authenticator::FromEntries(std::vector<std::pair<std::string, Principal>> entries) {
  Authenticator a;
  a.enabled_ = true;
  a.entries_ = std::move(entries);
  return a;
}

Authenticator Authenticator::FromFile(const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node root = io::LoadYamlFile(path);
  const YAML::Node tokens = io::Require(file, root, "tokens");
  if (!tokens.IsSequence()) throw io::ErrorAtNode(file, tokens, "'tokens' must be a list");
  std::vector<std::pair<std::string, Principal>> entries;
  std::set<std::string> names;
  for (const YAML::Node& t : tokens) {
    if (!t.IsMap()) throw io::ErrorAtNode(file, t, "each token must be a mapping");
    for (const auto& kv : t) {
      const std::string key = kv.first.as<std::string>();
      if (key != "name" && key != "token" && key != "role" && key != "sessions") {
        throw io::ErrorAtNode(file, kv.first, "unknown key '" + key + "' (name, token, role, sessions)");
      }
    }
    Principal p;
    p.name = io::ReadString(file, io::Require(file, t, "name"), "name");
    const std::string token = io::ReadString(file, io::Require(file, t, "token"), "token");
    if (token.size() < 16) throw io::ErrorAtNode(file, t["token"], "token must have >= 16 characters");
    const std::string role = io::ReadString(file, io::Require(file, t, "role"), "role");
    if (role == "robot") {
      p.role = Role::kRobot;
    } else if (role == "operator") {
      p.role = Role::kOperator;
    } else if (role == "admin") {
      p.role = Role::kAdmin;
    } else {
      throw io::ErrorAtNode(file, t["role"], "role must be robot, operator or admin, got '" + role + "'");
    }
    if (t["sessions"]) {
      if (p.role != Role::kRobot) throw io::ErrorAtNode(file, t["sessions"], "'sessions' is for robot tokens");
      if (!t["sessions"].IsSequence()) throw io::ErrorAtNode(file, t["sessions"], "'sessions' must be a list");
      for (const YAML::Node& s : t["sessions"]) p.sessions.push_back(io::ReadString(file, s, "session"));
    } else if (p.role == Role::kRobot) {
      throw io::ErrorAtNode(file, t, "a robot token needs 'sessions'");
    }
    if (!names.insert(p.name).second) throw io::ErrorAtNode(file, t, "duplicate name '" + p.name + "'");
    for (const auto& e : entries) {
      if (e.first == token) throw io::ErrorAtNode(file, t, "token of '" + p.name + "' is not unique");
    }
    entries.emplace_back(token, std::move(p));
  }
  return FromEntries(std::move(entries));
}

grpc::Status Authenticator::Authenticate(std::string_view authorization, Principal* principal) const {
  if (!enabled_) {
    *principal = Principal{"anonymous", Role::kAdmin, {}};
    return grpc::Status::OK;
  }
  constexpr std::string_view kBearer = "Bearer ";
  if (authorization.empty()) {
    return {grpc::StatusCode::UNAUTHENTICATED, "missing 'authorization: Bearer <token>' metadata"};
  }
  if (authorization.substr(0, kBearer.size()) != kBearer) {
    return {grpc::StatusCode::UNAUTHENTICATED, "authorization metadata must be 'Bearer <token>'"};
  }
  const std::string_view token = authorization.substr(kBearer.size());
  // Every entry is compared, so the time does not say which one matched.
  const Principal* found = nullptr;
  for (const auto& [t, p] : entries_) {
    if (ConstantTimeEquals(t, token)) found = &p;
  }
  if (!found) return {grpc::StatusCode::UNAUTHENTICATED, "unknown token"};
  *principal = *found;
  return grpc::Status::OK;
}

grpc::Status Authorize(const Principal& p, Action action, const std::string& session_id) {
  bool allowed = false;
  switch (p.role) {
    case Role::kAdmin: allowed = true; break;
    case Role::kOperator:
      allowed = action == Action::kGetModel || action == Action::kGetSession ||
                action == Action::kListSessions || action == Action::kGetOverlay;
      break;
    case Role::kRobot:
      if (action == Action::kLocalize || action == Action::kGetSession) {
        for (const std::string& s : p.sessions) allowed = allowed || s == session_id;
        if (!allowed) {
          return {grpc::StatusCode::PERMISSION_DENIED,
                  "the robot token '" + p.name + "' does not cover session '" + session_id + "'"};
        }
      }
      break;
  }
  if (allowed) return grpc::Status::OK;
  return {grpc::StatusCode::PERMISSION_DENIED,
          std::string("role ") + ToString(p.role) + " may not call " + ToString(action)};
}

}  // namespace ulysse::server
