#pragma once
// The gRPC transport over SessionService (callback API). Callbacks only
// authenticate, check roles and queue work on the WorkerPool; every handler
// runs on a worker. Frames of a session share the session's strand, so they
// are processed in order; a full pool answers RESOURCE_EXHAUSTED.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>

#include <grpcpp/grpcpp.h>

#include "server/auth.h"
#include "server/metrics.h"
#include "server/session_service.h"
#include "server/worker_pool.h"
#include "ulysse/v1/localizer.grpc.pb.h"

namespace ulysse::server {

class FrameStream;
class UnaryCall;

class GrpcService final : public v1::Localizer::CallbackService {
 public:
  // `max_queue_wait_ms`: frames are refused (RESOURCE_EXHAUSTED, shed) when
  // the work queued ahead of them would make them wait longer than this.
  GrpcService(SessionService* service, WorkerPool* pool, const Authenticator* auth, Metrics* metrics,
              int max_pending_per_stream, double max_queue_wait_ms);

  // Shutdown, step 1: new calls get UNAVAILABLE; open streams stop reading,
  // answer their in-flight frames, then end with UNAVAILABLE.
  void StartDraining();
  bool draining() const { return draining_; }
  int OpenStreams() const;
  // Calls of this service not over yet (unary and streams; the health and
  // reflection services are not counted).
  int OpenCalls() const;
  // Shutdown, step 2: blocks until every call of this service is over
  // (status sent or call cancelled) or `deadline`; true when none is left.
  bool WaitForCalls(std::chrono::system_clock::time_point deadline);

  grpc::ServerUnaryReactor* UploadModel(grpc::CallbackServerContext* ctx, const v1::UploadModelRequest* request,
                                        v1::Model* response) override;
  grpc::ServerUnaryReactor* GetModel(grpc::CallbackServerContext* ctx, const v1::GetModelRequest* request,
                                     v1::Model* response) override;
  grpc::ServerUnaryReactor* CreateSession(grpc::CallbackServerContext* ctx, const v1::CreateSessionRequest* request,
                                          v1::Session* response) override;
  grpc::ServerUnaryReactor* GetSession(grpc::CallbackServerContext* ctx, const v1::GetSessionRequest* request,
                                       v1::Session* response) override;
  grpc::ServerUnaryReactor* ListSessions(grpc::CallbackServerContext* ctx, const v1::ListSessionsRequest* request,
                                         v1::ListSessionsResponse* response) override;
  grpc::ServerUnaryReactor* DeleteSession(grpc::CallbackServerContext* ctx, const v1::DeleteSessionRequest* request,
                                          v1::DeleteSessionResponse* response) override;
  grpc::ServerUnaryReactor* ResetPose(grpc::CallbackServerContext* ctx, const v1::ResetPoseRequest* request,
                                      v1::Session* response) override;
  grpc::ServerUnaryReactor* GetOverlay(grpc::CallbackServerContext* ctx, const v1::GetOverlayRequest* request,
                                       v1::Overlay* response) override;
  grpc::ServerUnaryReactor* LocalizeFrame(grpc::CallbackServerContext* ctx, const v1::Frame* request,
                                          v1::Localization* response) override;
  grpc::ServerBidiReactor<v1::Frame, v1::Localization>* Localize(grpc::CallbackServerContext* ctx) override;

 private:
  friend class FrameStream;
  friend class UnaryCall;
  void CallStarted();
  void CallEnded();
  // Authentication and authorization of a call; OK or the refusal.
  grpc::Status Check(grpc::CallbackServerContext* ctx, Action action, const std::string& session_id,
                     Principal* principal) const;
  template <typename Fn>
  grpc::ServerUnaryReactor* Unary(grpc::CallbackServerContext* ctx, const char* rpc, Action action,
                                  const std::string& session_id, const std::string& strand, Fn fn);
  void Refused(const char* rpc, const grpc::Status& status);
  // Queues a frame's work on its session's strand; OK, or the refusal to
  // answer (over capacity: shed; queue full; shutting down).
  grpc::Status SubmitFrame(const std::string& session_id, int64_t sequence, std::function<void()> task);
  // The answer to a task the pool did not queue: its queue full (busy) or
  // stopped (shutting down).
  grpc::Status NotQueued(WorkerPool::Admission admission) const;
  void Register(FrameStream* stream);
  void Unregister(FrameStream* stream);

  SessionService* service_;
  WorkerPool* pool_;
  const Authenticator* auth_;
  Metrics* metrics_;
  const int max_pending_per_stream_;
  const double max_queue_wait_ms_;
  std::atomic<bool> draining_{false};
  mutable std::mutex streams_mutex_;
  std::set<FrameStream*> streams_;
  mutable std::mutex calls_mutex_;
  std::condition_variable calls_done_;
  int open_calls_ = 0;
};

}  // namespace ulysse::server
