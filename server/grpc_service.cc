#include "server/grpc_service.h"

#include <chrono>
#include <deque>
#include <map>
#include <thread>

#include "server/log.h"

namespace ulysse::server {
namespace {

using grpc::Status;
using grpc::StatusCode;

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

const char* CodeName(StatusCode code) {
  switch (code) {
    case StatusCode::OK: return "OK";
    case StatusCode::CANCELLED: return "CANCELLED";
    case StatusCode::UNKNOWN: return "UNKNOWN";
    case StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case StatusCode::NOT_FOUND: return "NOT_FOUND";
    case StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case StatusCode::ABORTED: return "ABORTED";
    case StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case StatusCode::INTERNAL: return "INTERNAL";
    case StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case StatusCode::DATA_LOSS: return "DATA_LOSS";
    case StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "OTHER";
  }
}

const Status kDraining{StatusCode::UNAVAILABLE, "the server is shutting down"};
const Status kBusy{StatusCode::RESOURCE_EXHAUSTED, "the server is at capacity (worker queue full); retry later"};

// Runs a frame's processing on a worker. A store read that fails in it (the
// shared store unreachable) answers the frame UNAVAILABLE instead of ending
// the worker; `done` is called once either way.
void ProcessFrameGuarded(SessionService* service, const v1::Frame& frame, const FrameTiming& timing,
                         SessionService::FrameDone done) {
  auto answered = std::make_shared<std::atomic<bool>>(false);
  auto once = [answered, done](const Status& s, v1::Localization r) {
    if (!answered->exchange(true)) done(s, std::move(r));
  };
  try {
    service->ProcessFrame(frame, timing, once);
  } catch (const StoreUnavailable& e) {
    once(Status(StatusCode::UNAVAILABLE, std::string(e.what()) + "; the frame was not processed: send it again"),
         v1::Localization());
  } catch (const std::exception& e) {
    LogError("handler_exception", {{"rpc", "Localize"}, {"what", e.what()}});
    once(Status(StatusCode::INTERNAL, std::string("internal error: ") + e.what()), v1::Localization());
  }
}

}  // namespace

// A unary call's reactor (instead of DefaultReactor) so that the service
// knows when the call is really over (status sent or call cancelled): the
// shutdown waits for that before closing connections.
class UnaryCall final : public grpc::ServerUnaryReactor {
 public:
  explicit UnaryCall(GrpcService* owner) : owner_(owner) { owner_->CallStarted(); }
  void OnDone() override {
    GrpcService* owner = owner_;
    delete this;
    owner->CallEnded();
  }

 private:
  GrpcService* owner_;
};

// One Localize stream. Reads are paused while max_pending frames are in
// flight (backpressure instead of an unbounded buffer); replies are written
// in the order the frames were read, one write at a time. gRPC operations are
// started outside the lock; Finish only once nothing is in flight, so no
// worker callback can outlive the reactor.
class FrameStream final : public grpc::ServerBidiReactor<v1::Frame, v1::Localization> {
 public:
  FrameStream(GrpcService* owner, grpc::CallbackServerContext* ctx) : owner_(owner), ctx_(ctx) {
    owner_->CallStarted();
    owner_->Register(this);
    Status s = owner_->draining() ? kDraining : owner_->Check(ctx_, Action::kLocalize, "", &principal_);
    // A robot's session is only known with the first frame: the role check
    // here accepts any robot; the session check comes per frame.
    if (s.ok() || (s.error_code() == StatusCode::PERMISSION_DENIED && principal_.role == Role::kRobot)) {
      reading_ = true;
      StartRead(&read_);
    } else {
      owner_->Refused("Localize", s);
      finished_ = true;
      Finish(s);
    }
  }

  void Drain() {
    std::unique_lock lock(mutex_);
    draining_ = true;
    Act(lock);
  }

  void OnReadDone(bool ok) override {
    std::unique_lock lock(mutex_);
    reading_ = false;
    if (!ok) {
      reads_done_ = true;
      return Act(lock);
    }
    // A read pending when the call was finished (cancelled, drained) can
    // still bring a frame: it must not reach a worker, which would run after
    // OnDone deleted this stream. The client gave the call up; it resends.
    if (finished_ || broken_) return Act(lock);
    const uint64_t index = next_index_++;
    auto frame = std::make_shared<v1::Frame>(std::move(read_));
    read_.Clear();
    Status refusal;
    if (session_id_.empty()) session_id_ = frame->session_id();
    if (frame->session_id() != session_id_) {
      refusal = {StatusCode::INVALID_ARGUMENT,
                 "frame.session_id: this stream carries session '" + session_id_ + "', got '" + frame->session_id() + "'"};
    } else {
      refusal = Authorize(principal_, Action::kLocalize, frame->session_id());
    }
    if (refusal.ok()) {
      ++in_flight_;
      FrameTiming timing;
      timing.receive_unix_s = UnixNow();
      refusal = owner_->SubmitFrame(session_id_, frame->sequence(), [this, frame, index, timing]() mutable {
        timing.started = std::chrono::steady_clock::now();
        if (Status refused = RefusingAll(); !refused.ok()) return Completed(index, frame->sequence(), refused, {});
        ProcessFrameGuarded(owner_->service_, *frame, timing, [this, index, frame](const Status& s, v1::Localization r) {
          Completed(index, frame->sequence(), s, std::move(r));
        });
      });
      if (!refusal.ok()) --in_flight_;
    }
    if (!refusal.ok()) {
      owner_->Refused("Localize", refusal);
      v1::Localization r;
      r.set_session_id(frame->session_id());
      r.set_sequence(frame->sequence());
      r.mutable_error()->set_code(refusal.error_code());
      r.mutable_error()->set_message(refusal.error_message());
      done_[index] = std::move(r);
    }
    Act(lock);
  }

  void OnWriteDone(bool ok) override {
    std::unique_lock lock(mutex_);
    writing_ = false;
    if (!ok) broken_ = true;
    Act(lock);
  }

  void OnCancel() override {
    std::unique_lock lock(mutex_);
    broken_ = true;
    Act(lock);
  }

  void OnDone() override {
    GrpcService* owner = owner_;
    owner->Unregister(this);
    while (holds_.load() > 0) std::this_thread::yield();
    delete this;
    owner->CallEnded();
  }

  std::atomic<int> holds_{0};

 private:
  // Runs on a worker or the committer. Its Act may Finish the call, after
  // which gRPC runs OnDone on its own thread: the hold keeps OnDone from
  // deleting the stream until this has let go of the lock.
  void Completed(uint64_t index, int64_t sequence, const Status& s, v1::Localization r) {
    holds_++;
    CompletedHeld(index, sequence, s, std::move(r));
    holds_--;
  }
  void CompletedHeld(uint64_t index, int64_t sequence, const Status& s, v1::Localization r) {
    std::unique_lock lock(mutex_);
    --in_flight_;
    if ((s.error_code() == StatusCode::UNAVAILABLE || s.error_code() == StatusCode::ABORTED) && refusing_all_.ok()) {
      refusing_all_ = s;
    }
    if (!s.ok()) {
      owner_->Refused("Localize", s);
      r.Clear();
      r.set_session_id(session_id_);
      r.set_sequence(sequence);
      r.mutable_error()->set_code(s.error_code());
      r.mutable_error()->set_message(s.error_message());
    }
    done_[index] = std::move(r);
    Act(lock);
  }

  // After a frame refused UNAVAILABLE or ABORTED (this replica cannot serve
  // the session now) the client sends it again, on a new call: the frames
  // behind it on this stream are refused the same way, unprocessed, so that
  // none of them is processed ahead of it (which would make its resend too
  // old to be processed).
  Status RefusingAll() {
    std::lock_guard lock(mutex_);
    return refusing_all_;
  }

  // Decides under the lock, then starts the gRPC operations without it.
  // Between the decision and the start another thread may find the call
  // over (OnCancel): it must not Finish then, or the read started after it
  // would land in a reactor that OnDone deletes. So Finish waits until no
  // operation is being started, and the thread that started the last one
  // looks again.
  void Act(std::unique_lock<std::mutex>& lock) {
    for (;;) {
      if (finished_) return;
      bool start_write = false, start_read = false, finish = false;
      Status finish_status;
      if (!writing_ && !broken_) {
        auto it = done_.find(next_write_);
        if (it != done_.end()) {
          write_ = std::move(it->second);
          done_.erase(it);
          ++next_write_;
          writing_ = true;
          start_write = true;
        }
      }
      const bool stop_reading = reads_done_ || draining_ || broken_;
      if (!stop_reading && !reading_ && in_flight_ < owner_->max_pending_per_stream_) {
        reading_ = true;
        start_read = true;
      }
      const bool all_written = done_.empty() && !writing_;
      if (stop_reading && in_flight_ == 0 && (all_written || broken_) && !writing_ && starting_ == 0) {
        finished_ = true;
        finish = true;
        finish_status = broken_ ? Status(StatusCode::CANCELLED, "stream broken")
                        : (draining_ && !reads_done_) ? kDraining : Status::OK;
      }
      if (!start_write && !start_read && !finish) return;
      const int started = (start_write ? 1 : 0) + (start_read ? 1 : 0);
      starting_ += started;
      lock.unlock();
      if (start_write) StartWrite(&write_);
      if (start_read) StartRead(&read_);
      if (finish) Finish(finish_status);
      lock.lock();
      starting_ -= started;
      if (finish) return;
    }
  }

  GrpcService* owner_;
  grpc::CallbackServerContext* ctx_;
  Principal principal_;
  std::mutex mutex_;
  v1::Frame read_;
  v1::Localization write_;
  std::string session_id_;
  uint64_t next_index_ = 0, next_write_ = 0;
  std::map<uint64_t, v1::Localization> done_;  // answered, waiting for their turn
  int in_flight_ = 0;
  bool reading_ = false, writing_ = false, reads_done_ = false, draining_ = false, broken_ = false;
  bool finished_ = false;
  int starting_ = 0;  // operations decided under the lock, being started outside it
  Status refusing_all_;
};

GrpcService::GrpcService(SessionService* service, WorkerPool* pool, const Authenticator* auth, Metrics* metrics,
                         int max_pending_per_stream, double max_queue_wait_ms)
    : service_(service), pool_(pool), auth_(auth), metrics_(metrics),
      max_pending_per_stream_(std::max(1, max_pending_per_stream)), max_queue_wait_ms_(max_queue_wait_ms) {}

Status GrpcService::SubmitFrame(const std::string& session_id, int64_t sequence, std::function<void()> task) {
  // A resent frame is answered from the stored history at no cost: never shed.
  const double limit = service_->IsResend(session_id, sequence) ? 0 : max_queue_wait_ms_;
  const WorkerPool::Admission admission = pool_->Submit(session_id, std::move(task), limit);
  switch (admission) {
    case WorkerPool::Admission::kQueued:
      return Status::OK;
    case WorkerPool::Admission::kOverloaded: {
      if (metrics_) metrics_->FrameShed();
      char message[200];
      std::snprintf(message, sizeof message,
                    "the server is over capacity: frame %lld would wait more than %.0f ms behind other robots' "
                    "frames; not processed (send the next one)",
                    static_cast<long long>(sequence), max_queue_wait_ms_);
      return {StatusCode::RESOURCE_EXHAUSTED, message};
    }
    case WorkerPool::Admission::kFull:
    case WorkerPool::Admission::kStopped:
      return NotQueued(admission);
  }
  return kDraining;  // not reached: every Admission is handled above
}

Status GrpcService::NotQueued(WorkerPool::Admission admission) const {
  return admission == WorkerPool::Admission::kFull && !draining_ ? kBusy : kDraining;
}

Status GrpcService::Check(grpc::CallbackServerContext* ctx, Action action, const std::string& session_id,
                          Principal* principal) const {
  std::string authorization;
  const auto& md = ctx->client_metadata();
  auto it = md.find("authorization");
  if (it != md.end()) authorization.assign(it->second.data(), it->second.size());
  if (Status s = auth_->Authenticate(authorization, principal); !s.ok()) return s;
  return Authorize(*principal, action, session_id);
}

void GrpcService::Refused(const char* rpc, const Status& status) {
  if (metrics_) metrics_->Error(rpc, CodeName(status.error_code()));
}

template <typename Fn>
grpc::ServerUnaryReactor* GrpcService::Unary(grpc::CallbackServerContext* ctx, const char* rpc, Action action,
                                             const std::string& session_id, const std::string& strand, Fn fn) {
  grpc::ServerUnaryReactor* reactor = new UnaryCall(this);
  Principal principal;
  Status s = draining_ ? kDraining : Check(ctx, action, session_id, &principal);
  if (s.ok()) {
    const WorkerPool::Admission admission = pool_->Submit(strand, [this, reactor, rpc, fn]() mutable {
      Status result;
      try {
        result = fn();
      } catch (const StoreUnavailable& e) {
        result = Status(StatusCode::UNAVAILABLE, std::string(e.what()) + "; retry");
      } catch (const std::exception& e) {
        LogError("handler_exception", {{"rpc", rpc}, {"what", e.what()}});
        result = Status(StatusCode::INTERNAL, std::string("internal error: ") + e.what());
      }
      if (!result.ok()) Refused(rpc, result);
      reactor->Finish(result);
    });
    if (metrics_) metrics_->SetQueueDepth(pool_->Queued());
    if (admission == WorkerPool::Admission::kQueued) return reactor;
    s = NotQueued(admission);
  }
  Refused(rpc, s);
  reactor->Finish(s);
  return reactor;
}

grpc::ServerUnaryReactor* GrpcService::UploadModel(grpc::CallbackServerContext* ctx,
                                                   const v1::UploadModelRequest* req, v1::Model* resp) {
  return Unary(ctx, "UploadModel", Action::kUploadModel, "", "",
               [this, req, resp] { return service_->UploadModel(*req, resp); });
}
grpc::ServerUnaryReactor* GrpcService::GetModel(grpc::CallbackServerContext* ctx, const v1::GetModelRequest* req,
                                                v1::Model* resp) {
  return Unary(ctx, "GetModel", Action::kGetModel, "", "", [this, req, resp] { return service_->GetModel(*req, resp); });
}
grpc::ServerUnaryReactor* GrpcService::CreateSession(grpc::CallbackServerContext* ctx,
                                                     const v1::CreateSessionRequest* req, v1::Session* resp) {
  return Unary(ctx, "CreateSession", Action::kCreateSession, req->session_id(), req->session_id(),
               [this, req, resp] { return service_->CreateSession(*req, resp); });
}
grpc::ServerUnaryReactor* GrpcService::GetSession(grpc::CallbackServerContext* ctx, const v1::GetSessionRequest* req,
                                                  v1::Session* resp) {
  return Unary(ctx, "GetSession", Action::kGetSession, req->session_id(), "",
               [this, req, resp] { return service_->GetSession(*req, resp); });
}
grpc::ServerUnaryReactor* GrpcService::ListSessions(grpc::CallbackServerContext* ctx,
                                                    const v1::ListSessionsRequest* req,
                                                    v1::ListSessionsResponse* resp) {
  return Unary(ctx, "ListSessions", Action::kListSessions, "", "",
               [this, req, resp] { return service_->ListSessions(*req, resp); });
}
grpc::ServerUnaryReactor* GrpcService::DeleteSession(grpc::CallbackServerContext* ctx,
                                                     const v1::DeleteSessionRequest* req,
                                                     v1::DeleteSessionResponse*) {
  return Unary(ctx, "DeleteSession", Action::kDeleteSession, req->session_id(), req->session_id(),
               [this, req] { return service_->DeleteSession(*req); });
}
grpc::ServerUnaryReactor* GrpcService::ResetPose(grpc::CallbackServerContext* ctx, const v1::ResetPoseRequest* req,
                                                 v1::Session* resp) {
  return Unary(ctx, "ResetPose", Action::kResetPose, req->session_id(), req->session_id(),
               [this, req, resp] { return service_->ResetPose(*req, resp); });
}
grpc::ServerUnaryReactor* GrpcService::GetOverlay(grpc::CallbackServerContext* ctx, const v1::GetOverlayRequest* req,
                                                  v1::Overlay* resp) {
  return Unary(ctx, "GetOverlay", Action::kGetOverlay, req->session_id(), req->session_id(),
               [this, req, resp] { return service_->GetOverlay(*req, resp); });
}

grpc::ServerUnaryReactor* GrpcService::LocalizeFrame(grpc::CallbackServerContext* ctx, const v1::Frame* req,
                                                     v1::Localization* resp) {
  grpc::ServerUnaryReactor* reactor = new UnaryCall(this);
  Principal principal;
  Status s = draining_ ? kDraining : Check(ctx, Action::kLocalize, req->session_id(), &principal);
  if (s.ok()) {
    FrameTiming timing;
    timing.receive_unix_s = UnixNow();
    s = SubmitFrame(req->session_id(), req->sequence(), [this, reactor, req, resp, timing]() mutable {
      timing.started = std::chrono::steady_clock::now();
      ProcessFrameGuarded(service_, *req, timing, [this, reactor, resp](const Status& st, v1::Localization r) {
        if (st.ok()) {
          *resp = std::move(r);
        } else {
          Refused("LocalizeFrame", st);
        }
        reactor->Finish(st);
      });
    });
    if (metrics_) metrics_->SetQueueDepth(pool_->Queued());
    if (s.ok()) return reactor;
  }
  Refused("LocalizeFrame", s);
  reactor->Finish(s);
  return reactor;
}

grpc::ServerBidiReactor<v1::Frame, v1::Localization>* GrpcService::Localize(grpc::CallbackServerContext* ctx) {
  return new FrameStream(this, ctx);
}

void GrpcService::Register(FrameStream* stream) {
  std::lock_guard lock(streams_mutex_);
  streams_.insert(stream);
  if (metrics_) metrics_->SetActiveStreams(static_cast<double>(streams_.size()));
}

void GrpcService::Unregister(FrameStream* stream) {
  std::lock_guard lock(streams_mutex_);
  streams_.erase(stream);
  if (metrics_) metrics_->SetActiveStreams(static_cast<double>(streams_.size()));
}

void GrpcService::CallStarted() {
  std::lock_guard lock(calls_mutex_);
  ++open_calls_;
}

void GrpcService::CallEnded() {
  std::lock_guard lock(calls_mutex_);
  if (--open_calls_ == 0) calls_done_.notify_all();
}

int GrpcService::OpenCalls() const {
  std::lock_guard lock(calls_mutex_);
  return open_calls_;
}

bool GrpcService::WaitForCalls(std::chrono::system_clock::time_point deadline) {
  std::unique_lock lock(calls_mutex_);
  return calls_done_.wait_until(lock, deadline, [this] { return open_calls_ == 0; });
}

int GrpcService::OpenStreams() const {
  std::lock_guard lock(streams_mutex_);
  return static_cast<int>(streams_.size());
}

void GrpcService::StartDraining() {
  draining_ = true;
  std::vector<FrameStream*> streams;
  {
    std::lock_guard lock(streams_mutex_);
    for (FrameStream* s : streams_) {
      s->holds_++;
      streams.push_back(s);
    }
  }
  for (FrameStream* s : streams) {
    s->Drain();
    s->holds_--;
  }
}

}  // namespace ulysse::server
