// Tokens file parsing, authentication and the role matrix.
#include <gtest/gtest.h>

#include <fstream>

#include "core/base/error.h"
#include "server/auth.h"
#include "tests/server/server_process.h"

namespace ulysse::server {
namespace {

using ulysse::testing::TempDir;

TEST(ConstantTimeEquals, ComparesWholeStrings) {
  EXPECT_TRUE(ConstantTimeEquals("abcdef", "abcdef"));
  EXPECT_FALSE(ConstantTimeEquals("abcdef", "abcdeg"));
  EXPECT_FALSE(ConstantTimeEquals("abcdef", "abcde"));
  EXPECT_FALSE(ConstantTimeEquals("", "a"));
  EXPECT_TRUE(ConstantTimeEquals("", ""));
}

std::filesystem::path Write(const TempDir& dir, const std::string& text) {
  const auto p = dir.path() / "tokens.yaml";
  std::ofstream(p) << text;
  return p;
}

const char* kTokens = R"(tokens:
  - name: robot-1
    token: robot-token-0123456789
    role: robot
    sessions: [r1, r2]
  - name: ops
    token: operator-token-0123456789
    role: operator
  - name: root
    token: admin-token-0123456789
    role: admin
)";

TEST(Authenticator, ReadsTheTokensFile) {
  TempDir dir;
  const Authenticator auth = Authenticator::FromFile(Write(dir, kTokens));
  ASSERT_TRUE(auth.enabled());
  Principal p;
  ASSERT_TRUE(auth.Authenticate("Bearer robot-token-0123456789", &p).ok());
  EXPECT_EQ(p.name, "robot-1");
  EXPECT_EQ(p.role, Role::kRobot);
  EXPECT_EQ(p.sessions, (std::vector<std::string>{"r1", "r2"}));
  ASSERT_TRUE(auth.Authenticate("Bearer admin-token-0123456789", &p).ok());
  EXPECT_EQ(p.role, Role::kAdmin);
}

TEST(Authenticator, RefusesMissingMalformedAndUnknownTokens) {
  TempDir dir;
  const Authenticator auth = Authenticator::FromFile(Write(dir, kTokens));
  Principal p;
  grpc::Status s = auth.Authenticate("", &p);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(s.error_message().find("missing"), std::string::npos);
  s = auth.Authenticate("Basic abc", &p);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(s.error_message().find("Bearer"), std::string::npos);
  s = auth.Authenticate("Bearer robot-token-012345678", &p);  // one character short
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(s.error_message(), "unknown token");  // the token itself is never echoed
}

TEST(Authenticator, WithoutFileEveryoneIsAdmin) {
  const Authenticator auth;
  Principal p;
  ASSERT_TRUE(auth.Authenticate("", &p).ok());
  EXPECT_EQ(p.role, Role::kAdmin);
}

TEST(Authenticator, BadFilesNameTheLine) {
  TempDir dir;
  struct Case {
    const char* text;
    const char* expected;
  } cases[] = {
      {"tokens:\n  - name: a\n    token: short\n    role: admin\n", "tokens.yaml:3: token must have >= 16"},
      {"tokens:\n  - name: a\n    token: aaaaaaaaaaaaaaaaaaaa\n    role: king\n", "tokens.yaml:4: role must be"},
      {"tokens:\n  - name: a\n    token: aaaaaaaaaaaaaaaaaaaa\n    role: robot\n", "needs 'sessions'"},
      {"tokens:\n  - name: a\n    token: aaaaaaaaaaaaaaaaaaaa\n    role: admin\n    colour: red\n", "unknown key 'colour'"},
      {"tokens:\n  - name: a\n    token: aaaaaaaaaaaaaaaaaaaa\n    role: admin\n"
       "  - name: b\n    token: aaaaaaaaaaaaaaaaaaaa\n    role: admin\n",
       "not unique"},
      {"users: []\n", "missing key 'tokens'"},
  };
  for (const Case& c : cases) {
    try {
      Authenticator::FromFile(Write(dir, c.text));
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find("aaaaaaaaaaaaaaaaaaaa"), std::string::npos) << "token leaked: " << e.what();
    }
  }
}

TEST(Authorize, RoleMatrix) {
  const Principal robot{"r", Role::kRobot, {"r1"}};
  const Principal op{"o", Role::kOperator, {}};
  const Principal admin{"a", Role::kAdmin, {}};
  struct Case {
    const Principal* who;
    Action action;
    const char* session;
    bool allowed;
  } cases[] = {
      {&robot, Action::kLocalize, "r1", true},       {&robot, Action::kLocalize, "r2", false},
      {&robot, Action::kGetSession, "r1", true},     {&robot, Action::kGetSession, "x", false},
      {&robot, Action::kListSessions, "", false},    {&robot, Action::kUploadModel, "", false},
      {&robot, Action::kCreateSession, "r1", false}, {&robot, Action::kResetPose, "r1", false},
      {&robot, Action::kGetOverlay, "r1", false},    {&robot, Action::kDeleteSession, "r1", false},
      {&op, Action::kGetSession, "x", true},         {&op, Action::kListSessions, "", true},
      {&op, Action::kGetOverlay, "x", true},         {&op, Action::kGetModel, "", true},
      {&op, Action::kLocalize, "x", false},          {&op, Action::kCreateSession, "x", false},
      {&op, Action::kResetPose, "x", false},         {&op, Action::kDeleteSession, "x", false},
      {&op, Action::kUploadModel, "", false},        {&admin, Action::kUploadModel, "", true},
      {&admin, Action::kCreateSession, "x", true},   {&admin, Action::kDeleteSession, "x", true},
      {&admin, Action::kResetPose, "x", true},       {&admin, Action::kLocalize, "x", true},
  };
  for (const Case& c : cases) {
    const grpc::Status s = Authorize(*c.who, c.action, c.session);
    EXPECT_EQ(s.ok(), c.allowed) << ToString(c.who->role) << " " << ToString(c.action) << " " << c.session;
    if (!c.allowed) {
      EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED);
      EXPECT_FALSE(s.error_message().empty());
    }
  }
}

}  // namespace
}  // namespace ulysse::server
