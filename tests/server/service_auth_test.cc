// Authentication and roles over loopback: each role's rights and each refusal.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/server/server_process.h"

namespace ulysse::testing {
namespace {

constexpr const char* kRobot = "robot-token-aaaaaaaaaaaa";
constexpr const char* kOperator = "operator-token-bbbbbbbbbbbb";
constexpr const char* kAdmin = "admin-token-cccccccccccc";

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    seq_ = &AirlockRun();
    const auto tokens = dir_.path() / "tokens.yaml";
    std::ofstream(tokens) << "tokens:\n"
                          << "  - {name: robot-a, token: " << kRobot << ", role: robot, sessions: [mine]}\n"
                          << "  - {name: ops, token: " << kOperator << ", role: operator}\n"
                          << "  - {name: root, token: " << kAdmin << ", role: admin}\n";
    server_ = std::make_unique<ServerProcess>(dir_.path() / "data",
                                              std::vector<std::string>{"--tokens-file", tokens.string()});
    ASSERT_TRUE(server_->Start());
    Client admin(server_->Options(kAdmin));
    v1::Model model;
    ASSERT_TRUE(admin.UploadModel(ModelRequestFromFile(seq_->model_path.string()), &model).ok());
    model_id_ = model.model_id();
    v1::Session s;
    ASSERT_TRUE(admin.CreateSession(SessionFor(*seq_, "mine", model_id_), &s).ok());
    ASSERT_TRUE(admin.CreateSession(SessionFor(*seq_, "theirs", model_id_), &s).ok());
  }
  void TearDown() override {
    const std::string log = server_->Log();
    for (const char* t : {kRobot, kOperator, kAdmin}) EXPECT_EQ(log.find(t), std::string::npos) << "token logged";
    EXPECT_EQ(server_->Stop(), 0);
  }

  TempDir dir_;
  const Sequence* seq_ = nullptr;
  std::unique_ptr<ServerProcess> server_;
  std::string model_id_;
};

TEST_F(AuthTest, MissingOrUnknownTokenIsUnauthenticated) {
  for (const char* token : {"", "not-a-known-token-xxxxxxxx"}) {
    Client c(server_->Options(token));
    v1::Session s;
    const grpc::Status st = c.GetSession("mine", &s);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED) << token;
    v1::Localization r;
    EXPECT_EQ(c.LocalizeFrame(FrameOf(*seq_, "mine", 0, 0), &r).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
}

TEST_F(AuthTest, RobotStreamsOnlyToItsSessions) {
  Client robot(server_->Options(kRobot));
  v1::Localization r;
  ASSERT_TRUE(robot.LocalizeFrame(FrameOf(*seq_, "mine", 0, 0), &r).ok());
  grpc::Status s = robot.LocalizeFrame(FrameOf(*seq_, "theirs", 0, 0), &r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(s.error_message().find("does not cover session 'theirs'"), std::string::npos) << s.error_message();
  v1::Session session;
  EXPECT_TRUE(robot.GetSession("mine", &session).ok());
  EXPECT_EQ(robot.GetSession("theirs", &session).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  v1::ListSessionsResponse list;
  EXPECT_EQ(robot.ListSessions(10, "", &list).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  v1::Model model;
  EXPECT_EQ(robot.UploadModel(ModelRequestFromFile(seq_->model_path.string()), &model).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(robot.CreateSession(SessionFor(*seq_, "mine2", model_id_), &session).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(robot.DeleteSession("mine").error_code(), grpc::StatusCode::PERMISSION_DENIED);

  // On a stream: a frame of another session is refused, the stream goes on.
  auto stream = robot.OpenRobotStream();
  ASSERT_TRUE(stream->Send(FrameOf(*seq_, "theirs", 1, 1)));
  v1::Localization refused;
  ASSERT_TRUE(stream->Next(&refused, std::chrono::seconds(20)));
  EXPECT_EQ(refused.error().code(), static_cast<int>(grpc::StatusCode::PERMISSION_DENIED));
  EXPECT_TRUE(stream->status().ok());
  stream->Close();
  // "theirs" never moved.
  Client admin(server_->Options(kAdmin));
  ASSERT_TRUE(admin.GetSession("theirs", &session).ok());
  EXPECT_EQ(session.last_sequence(), -1);
}

TEST_F(AuthTest, OperatorReadsButDoesNotChange) {
  Client op(server_->Options(kOperator));
  v1::Session session;
  EXPECT_TRUE(op.GetSession("theirs", &session).ok());
  v1::ListSessionsResponse list;
  ASSERT_TRUE(op.ListSessions(10, "", &list).ok());
  EXPECT_EQ(list.sessions_size(), 2);
  v1::Model model;
  EXPECT_TRUE(op.GetModel(model_id_, &model).ok());
  v1::Overlay overlay;  // allowed; no frame yet
  EXPECT_EQ(op.GetOverlay("theirs", &overlay).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(op.UploadModel(ModelRequestFromFile(seq_->model_path.string()), &model).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(op.CreateSession(SessionFor(*seq_, "x", model_id_), &session).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(op.DeleteSession("theirs").error_code(), grpc::StatusCode::PERMISSION_DENIED);
  v1::ResetPoseRequest reset;
  reset.set_session_id("theirs");
  *reset.mutable_world_from_cam() = ToPose(*seq_->initial_world_from_cam);
  EXPECT_EQ(op.ResetPose(reset, &session).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  v1::Localization r;
  EXPECT_EQ(op.LocalizeFrame(FrameOf(*seq_, "theirs", 0, 0), &r).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  // An operator's stream is refused as a whole.
  grpc::ClientContext context;
  op.Prepare(&context, false);
  auto rw = op.stub().Localize(&context);
  rw->Write(FrameOf(*seq_, "theirs", 0, 0));
  v1::Localization none;
  EXPECT_FALSE(rw->Read(&none));
  EXPECT_EQ(rw->Finish().error_code(), grpc::StatusCode::PERMISSION_DENIED);
}

TEST_F(AuthTest, AdminDoesEverything) {
  Client admin(server_->Options(kAdmin));
  v1::ResetPoseRequest reset;
  reset.set_session_id("theirs");
  *reset.mutable_world_from_cam() = ToPose(*seq_->initial_world_from_cam);
  v1::Session session;
  EXPECT_TRUE(admin.ResetPose(reset, &session).ok());
  EXPECT_EQ(session.reason(), "pose reset by an operator");
  v1::Localization r;
  EXPECT_TRUE(admin.LocalizeFrame(FrameOf(*seq_, "theirs", 0, 0), &r).ok());
  EXPECT_TRUE(admin.DeleteSession("theirs").ok());
  EXPECT_EQ(admin.GetSession("theirs", &session).error_code(), grpc::StatusCode::NOT_FOUND);
}

}  // namespace
}  // namespace ulysse::testing
