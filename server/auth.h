#pragma once
// Bearer tokens from a YAML file, with roles:
//   robot    streams frames to (and reads) the sessions its token names;
//   operator reads sessions, lists them, gets overlays and models;
//   admin    everything: models, create/delete/reset sessions, and the rest.
// A missing or unknown token is UNAUTHENTICATED; a known token without the
// right is PERMISSION_DENIED. Tokens are compared in constant time and never
// logged (the principal's `name` is what logs show).
//
// File format:
//   tokens:
//     - name: robot-7            # for logs
//       token: "s3cr3t..."       # >= 16 characters
//       role: robot
//       sessions: [robot-7]      # robot only
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <grpcpp/support/status.h>

namespace ulysse::server {

enum class Role { kRobot, kOperator, kAdmin };
const char* ToString(Role role);

struct Principal {
  std::string name;
  Role role = Role::kAdmin;
  std::vector<std::string> sessions;  // robot: the sessions it may use
};

enum class Action {
  kUploadModel, kGetModel, kCreateSession, kGetSession, kListSessions, kDeleteSession,
  kResetPose, kGetOverlay, kLocalize,
};
const char* ToString(Action action);

// Equal without an early exit on the first differing byte (length leaks, the
// content does not).
bool ConstantTimeEquals(std::string_view a, std::string_view b);

class Authenticator {
 public:
  // No tokens file: every caller is an anonymous admin (loopback development).
  Authenticator() = default;
  // Throws ulysse::Error "file:line: ..." on a malformed file.
  static Authenticator FromFile(const std::filesystem::path& path);
  static Authenticator FromEntries(std::vector<std::pair<std::string, Principal>> entries);

  bool enabled() const { return enabled_; }
  // `authorization` is the request's "authorization" metadata ("Bearer <token>"),
  // empty when absent.
  grpc::Status Authenticate(std::string_view authorization, Principal* principal) const;

 private:
  bool enabled_ = false;
  std::vector<std::pair<std::string, Principal>> entries_;  // token, principal
};

// OK or PERMISSION_DENIED naming the role and the action (never the token).
// `session_id` is the session the action touches (empty for none).
grpc::Status Authorize(const Principal& principal, Action action, const std::string& session_id);

}  // namespace ulysse::server
