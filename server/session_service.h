#pragma once
// The service's logic without gRPC transport: models, sessions and frames
// over a Storage. Every method is thread-safe; the gRPC layer calls them from
// worker threads (never from gRPC callbacks) and submits the frames of one
// session in order. Validation failures return INVALID_ARGUMENT/NOT_FOUND
// naming the field and change nothing.
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include <grpcpp/support/status.h>
#include <opencv2/core.hpp>

#include "core/scene/site_model.h"
#include "core/tracking/localizer.h"
#include "server/image_decode.h"
#include "server/metrics.h"
#include "server/relocalization_queue.h"
#include "server/session_lease.h"
#include "server/storage.h"
#include "ulysse/internal/state.pb.h"
#include "ulysse/v1/localizer.pb.h"

namespace ulysse::server {

struct ServiceOptions {
  int max_sessions = 10000;
  int64_t max_model_bytes = 64 << 20;
  int history_size = 64;  // results answerable to a resent frame (memory and store)
  ImageLimits image;
};

// When a frame arrived and when a worker took it, for the stage times.
struct FrameTiming {
  double receive_unix_s = 0;
  std::chrono::steady_clock::time_point received = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

class SessionService {
 public:
  // The result is handed over (moved): a Localization with its matched edges
  // is a few hundred allocations to copy, on the store's single thread.
  using FrameDone = std::function<void(const grpc::Status&, v1::Localization)>;

  SessionService(Storage* storage, Metrics* metrics, ServiceOptions options);

  grpc::Status UploadModel(const v1::UploadModelRequest& request, v1::Model* model);
  grpc::Status GetModel(const v1::GetModelRequest& request, v1::Model* model);
  grpc::Status CreateSession(const v1::CreateSessionRequest& request, v1::Session* session);
  grpc::Status GetSession(const v1::GetSessionRequest& request, v1::Session* session);
  grpc::Status ListSessions(const v1::ListSessionsRequest& request, v1::ListSessionsResponse* response);
  grpc::Status DeleteSession(const v1::DeleteSessionRequest& request);
  grpc::Status ResetPose(const v1::ResetPoseRequest& request, v1::Session* session);
  grpc::Status GetOverlay(const v1::GetOverlayRequest& request, v1::Overlay* overlay);

  // Processes one frame on the calling thread and calls `done` once its
  // result is durable (on the store's thread), or at once when refused or
  // replayed from the store. Frames of one session must arrive in order.
  void ProcessFrame(const v1::Frame& frame, const FrameTiming& timing, FrameDone done);
  // Blocking form (tests, LocalizeFrame).
  grpc::Status ProcessFrameSync(const v1::Frame& frame, v1::Localization* result);

  // A shared store: frames and resets are processed only under this
  // replica's lease on the session (session_ownership.cc). Call before serving.
  void UseLeases(SessionLeases* leases) { leases_ = leases; }
  // Drops the session's runtime if it was loaded under `epoch` (a lease lost).
  void ForgetRuntime(const std::string& session_id, int64_t epoch);

  int ActiveSessions() const;
  // True when `sequence` was already processed for a session in memory: a
  // resent frame, answered from the history at no cost (never shed).
  bool IsResend(const std::string& session_id, int64_t sequence) const;

 private:
  struct Runtime {
    std::mutex mutex;
    bool deleted = false;
    internal::SessionRecord record;  // session meta + state of the last acknowledged frame
    // record's last_sequence, readable without `mutex` (admission control
    // runs in gRPC callbacks, which must not wait for a frame's tracking).
    std::atomic<int64_t> last_sequence{-1};
    std::shared_ptr<const SiteModel> model;
    Camera camera;
    TrackerConfig config;
    MotionSpec motion;
    std::unique_ptr<Localizer> localizer;
    // Recent results (also those whose commit is still pending), newest last,
    // serialized as stored: read only for resends and operators, so the
    // reply itself can be moved out instead of copied.
    std::map<int64_t, std::string> recent;
    cv::Mat last_image;  // for GetOverlay; memory only
    int64_t last_image_sequence = -1;
    std::atomic<int64_t> epoch{-1};  // the lease under which it was loaded (shared store)
    // A background relocalization's answer, for the next frame to adopt
    // (guarded by `mutex`).
    std::optional<RelocalizeResult> relocalized;
    long long relocalized_step = 0;
    int64_t relocalized_sequence = -1;  // the frame it ran on
  };
  // Camera level and the like, after the localizer is made (create and restore).
  grpc::Status PrepareLocalizer(Runtime& rt);
  // Queues the Step's relocalization request, if any, off the worker.
  void SubmitRelocalization(const std::shared_ptr<Runtime>& rt, int64_t sequence);

  grpc::Status LoadModel(const std::string& model_id, const std::string& field,
                         std::shared_ptr<const SiteModel>* model);
  // The session's runtime, loaded from the store when not in memory.
  grpc::Status GetRuntime(const std::string& session_id, const std::string& field,
                          std::shared_ptr<Runtime>* runtime);
  // GetRuntime for a write: with a shared store, under this replica's lease
  // (taken from a live owner too with `force`), reloaded when the lease is new.
  grpc::Status GetOwnedRuntime(const std::string& session_id, const std::string& field,
                               std::shared_ptr<Runtime>* runtime, bool force = false);
  // The answer to a frame whose commit failed.
  grpc::Status CommitRefusal(const std::string& session_id, int64_t epoch, const StoreError& error);
  // A shared store: the session as the store has it (any replica answers).
  grpc::Status GetSessionFromStore(const v1::GetSessionRequest& request, v1::Session* session);
  // A shared store: OK when this replica holds the session and has its last
  // frame in memory; otherwise why no overlay can be drawn here.
  grpc::Status OverlayHere(const std::string& session_id);
  // The initial pose from a pose or correspondences; fills initial_method/error.
  grpc::Status InitialPose(const Runtime& rt, const v1::Pose* pose, const v1::Correspondences* corr,
                           const std::string& field, Rigid3* world_from_cam, v1::Session* session);
  void FillSession(const Runtime& rt, bool with_last, v1::Session* out) const;
  std::string RecordBlob(const Runtime& rt) const;
  void PublishSessionCount();

  Storage* storage_;
  Metrics* metrics_;
  ServiceOptions options_;
  SessionLeases* leases_ = nullptr;

  mutable std::mutex mutex_;  // guards the maps below
  std::unordered_map<std::string, std::shared_ptr<Runtime>> sessions_;
  std::unordered_map<std::string, std::shared_ptr<const SiteModel>> models_;
  std::mutex load_mutex_;     // one loader at a time (restores after a restart)
  // Last member: destroyed first, so no job runs on a service being torn down.
  std::unique_ptr<RelocalizationQueue> relocalizations_;
};

// SHA-256 of the canonical model content ("sha256:<hex>").
std::string ModelId(const v1::UploadModelRequest& request, v1::ModelFormat format);

// Parses uploaded model files; false with *error naming the field.
bool ParseModel(const v1::UploadModelRequest& request, v1::ModelFormat format, SiteModel* model,
                std::string* error);

}  // namespace ulysse::server
