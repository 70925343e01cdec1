// SessionService with a store shared by several replicas: which replica may
// process a session (its lease, session_lease.h), what a commit refused by
// the store's fencing means for the robot, and the operator reads that any
// replica answers from the store. Without leases (SQLite) every function
// here keeps the single-replica behaviour.
#include "core/scene/site_model.h"
#include "server/convert.h"
#include "server/session_service.h"

namespace ulysse::server {

using grpc::Status;
using grpc::StatusCode;

Status SessionService::GetOwnedRuntime(const std::string& session_id, const std::string& field,
                                       std::shared_ptr<Runtime>* out, bool force) {
  if (!leases_) return GetRuntime(session_id, field, out);
  std::string error;
  if (!ValidateId(session_id, field, &error)) return {StatusCode::INVALID_ARGUMENT, error};
  int64_t epoch = 0;
  if (Status s = leases_->Hold(session_id, force, &epoch); !s.ok()) {
    if (s.error_code() == StatusCode::NOT_FOUND) return {StatusCode::NOT_FOUND, field + ": no session '" + session_id + "'"};
    return s;
  }
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(session_id);
    if (it != sessions_.end()) {
      if (it->second->epoch == epoch) {
        *out = it->second;
        return Status::OK;
      }
      // Loaded under another lease (or none): another replica may have moved
      // the session on since; the store has its last acknowledged state.
      sessions_.erase(it);
    }
  }
  if (Status s = GetRuntime(session_id, field, out); !s.ok()) return s;
  (*out)->epoch = epoch;
  return Status::OK;
}

void SessionService::ForgetRuntime(const std::string& session_id, int64_t epoch) {
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(session_id);
    if (it == sessions_.end() || it->second->epoch != epoch) return;
    sessions_.erase(it);
  }
  PublishSessionCount();
}

Status SessionService::CommitRefusal(const std::string& session_id, int64_t epoch, const StoreError& error) {
  switch (error.kind) {
    case StoreFailure::kUnavailable:
      return {StatusCode::UNAVAILABLE, error.message + "; the frame was not acknowledged: send it again"};
    case StoreFailure::kFenced:
      if (leases_) leases_->Forget(session_id, epoch);
      return {StatusCode::ABORTED, error.message + "; send it again (through the proxy)"};
    case StoreFailure::kGone:
      if (leases_) leases_->Forget(session_id, epoch);
      return {StatusCode::NOT_FOUND, "frame.session_id: " + error.message};
    default:
      return {StatusCode::INTERNAL, "storage: " + error.message};
  }
}

Status SessionService::GetSessionFromStore(const v1::GetSessionRequest& request, v1::Session* out) {
  std::string error;
  if (!ValidateId(request.session_id(), "session_id", &error)) return {StatusCode::INVALID_ARGUMENT, error};
  auto row = storage_->GetSession(request.session_id());
  if (!row) return {StatusCode::NOT_FOUND, "session_id: no session '" + request.session_id() + "'"};
  internal::SessionRecord record;
  if (!record.ParseFromString(row->record_blob)) {
    return {StatusCode::DATA_LOSS, "stored session '" + request.session_id() + "' is corrupt: unreadable"};
  }
  *out = record.session();
  const auto last = storage_->RecentResults(request.session_id(), 1);
  if (!last.empty() && !out->mutable_last()->ParseFromString(last.front().second)) out->clear_last();
  return Status::OK;
}

Status SessionService::OverlayHere(const std::string& session_id) {
  if (!leases_) return Status::OK;
  std::string error;
  if (!ValidateId(session_id, "session_id", &error)) return {StatusCode::INVALID_ARGUMENT, error};
  std::shared_ptr<Runtime> rt;
  {
    std::lock_guard lock(mutex_);
    auto it = sessions_.find(session_id);
    if (it != sessions_.end()) rt = it->second;
  }
  if (rt && leases_->Holds(session_id)) {
    std::lock_guard lock(rt->mutex);
    if (!rt->last_image.empty()) return Status::OK;
  }
  if (!storage_->GetSession(session_id)) return {StatusCode::NOT_FOUND, "session_id: no session '" + session_id + "'"};
  return {StatusCode::FAILED_PRECONDITION,
          "session '" + session_id + "': replica '" + leases_->replica_id() +
              "' has seen no frame of it since it last took the session over (frame images stay in the memory "
              "of the replica that processes the session's frames and do not survive a failover); ask again "
              "after the next frame"};
}

}  // namespace ulysse::server
