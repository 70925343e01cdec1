#pragma once
// C++ client of the ulysse localization service.
//
//   ulysse::ClientOptions options;
//   options.target = "127.0.0.1:50051";
//   options.token = "...";                 // bearer token (see docs/api.md)
//   ulysse::Client client(options);
//   ulysse::v1::Session session;
//   grpc::Status s = client.GetSession("robot-7", &session);
//
//   auto stream = client.OpenRobotStream({});
//   stream->Send(frame);                   // reconnects and resends by itself
//   ulysse::v1::Localization result;
//   stream->Next(&result, std::chrono::seconds(5));
//
// Every unary call gets the options' deadline; every call carries the token,
// and every call about a session its id as `x-robot-id` metadata: a proxy in
// front of several replicas routes a robot's calls by it (deploy/haproxy).
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "ulysse/v1/localizer.grpc.pb.h"
#include "ulysse/v1/localizer.pb.h"

namespace ulysse {

struct ClientOptions {
  std::string target = "127.0.0.1:50051";
  std::string token;                        // empty: no authorization metadata
  // TLS: off unless `tls` or any PEM below is set. PEM contents, not paths
  // (ReadPemFile helps).
  bool tls = false;
  std::string tls_root_ca_pem;              // empty with tls: the system roots
  std::string tls_client_cert_pem;          // mutual TLS
  std::string tls_client_key_pem;
  std::string tls_server_name;              // override of the name checked in the certificate
  std::chrono::milliseconds deadline{10000};  // per unary call
  std::chrono::milliseconds keepalive_time{10000};
  std::chrono::milliseconds keepalive_timeout{5000};
  int max_message_bytes = 16 << 20;
  // Unary calls failing with UNAVAILABLE (e.g. the first call on a connection
  // to a restarted server) or ABORTED (a replica that lost the session) are
  // retried up to 4 attempts with backoff. Safe:
  // frames carry sequence numbers, uploads are content-addressed; a retried
  // CreateSession/DeleteSession may answer ALREADY_EXISTS/NOT_FOUND.
  bool retry_unavailable = true;
};

// Reads a whole file (PEM, model, image); throws std::runtime_error naming it.
std::string ReadFileBytes(const std::string& path);

// An UploadModelRequest from a model on disk: an .obj, or a .cao with every
// file it includes through load("..."), recursively, named relative to the
// main file's folder. Throws std::runtime_error naming the missing file.
v1::UploadModelRequest ModelRequestFromFile(const std::string& path, const std::string& name = "");

struct RobotStreamOptions {
  int max_in_flight = 8;  // frames sent and not yet answered, at most (Send blocks beyond)
  std::chrono::milliseconds reconnect_initial{100};
  std::chrono::milliseconds reconnect_max{2000};
  std::chrono::milliseconds give_up{30000};  // no successful reconnection for this long: fail
  // When set, each result is handed to it on the stream's reader thread, in
  // Send order, instead of being queued for Next (a load generator saves a
  // thread wake-up per frame). It must neither call the stream nor throw; it
  // has returned for every result once Close() returns.
  std::function<void(v1::Localization)> on_result;
  // The stream's x-robot-id; empty: the first frame's session id (the call
  // then starts with the first Send).
  std::string session_id;
  // Once the server refused a frame because it is over capacity
  // (RESOURCE_EXHAUSTED), and until it processes one again, the stream keeps
  // one frame in flight: the next is written once the last is answered, and
  // of the frames sent meanwhile only the newest goes, the older are skipped
  // (they would be refused too, at the cost of their transfer and parsing on
  // the busy server, and would be stale). A skipped frame is answered in its
  // turn with a RESOURCE_EXHAUSTED error of the stream's own ("skipped by the
  // client"). False: every frame is written as soon as it is sent.
  bool skip_when_over_capacity = true;
};

struct RobotStreamStats {
  int64_t sent = 0;        // frames given to Send
  int64_t written = 0;     // writes on the wire (resends included)
  int64_t answered = 0;    // results delivered
  int64_t reconnects = 0;
  int64_t resent = 0;      // frames written again after a reconnection
  // Frames a replica answered UNAVAILABLE or ABORTED (shutting down, the
  // session served elsewhere, the store away): not delivered, the stream
  // reconnected and sent them again.
  int64_t refused_retried = 0;
  // Frames never written because the server was over capacity and a newer
  // frame waited (RobotStreamOptions::skip_when_over_capacity).
  int64_t skipped = 0;
};

// A robot's stream of frames for one session. Frames are answered in order;
// after a dropped connection, a server restart, or a frame refused with
// UNAVAILABLE or ABORTED (the replica cannot serve the session now; through
// a proxy the next connection may reach another one) it reconnects (with
// backoff) and resends every unanswered frame: the server's sequence numbers
// make that exactly-once (already processed frames come back `replayed`).
class RobotStream {
 public:
  ~RobotStream();  // Close()
  RobotStream(const RobotStream&) = delete;
  RobotStream& operator=(const RobotStream&) = delete;

  // Queues a frame; blocks while max_in_flight frames are unanswered. False
  // once the stream failed for good (see status()).
  bool Send(v1::Frame frame);
  // The next result, in Send order. False on timeout, or when the stream is
  // closed or failed and every result was delivered.
  bool Next(v1::Localization* result, std::chrono::milliseconds timeout);
  // Waits until every sent frame is answered (results stay queued for Next).
  bool WaitAnswered(std::chrono::milliseconds timeout);
  // Ends the stream (unanswered frames are abandoned).
  void Close();
  // OK while healthy; the permanent error otherwise.
  grpc::Status status() const;
  RobotStreamStats stats() const;

 private:
  friend class Client;
  RobotStream(std::shared_ptr<grpc::Channel> channel, std::shared_ptr<v1::Localizer::Stub> stub,
              std::function<void(grpc::ClientContext*)> prepare, RobotStreamOptions options);
  void Run();

  std::shared_ptr<grpc::Channel> channel_;
  std::shared_ptr<v1::Localizer::Stub> stub_;
  std::function<void(grpc::ClientContext*)> prepare_;
  RobotStreamOptions options_;

  mutable std::mutex mutex_;
  std::condition_variable cv_;         // results, room to send, failure: the caller's threads
  std::condition_variable writer_cv_;  // frames to write, closing: the stream's writer
  // In Send order. Shared with the writer, which writes one outside the lock
  // while the reader may drop answered ones: no copy of the image per write.
  struct Pending {
    std::shared_ptr<const v1::Frame> frame;
    bool skipped = false;  // not written: answered by the stream itself
  };
  std::deque<Pending> unanswered_;
  bool over_capacity_ = false;  // the last answer was a RESOURCE_EXHAUSTED (skip_when_over_capacity)
  size_t written_on_connection_ = 0;   // of unanswered_, written on the current connection
  std::deque<v1::Localization> results_;
  bool closing_ = false;
  bool failed_ = false;
  grpc::Status status_;
  RobotStreamStats stats_;
  grpc::ClientContext* context_ = nullptr;  // of the current connection
  std::mutex join_mutex_;  // one Close joins thread_; a concurrent one waits for it
  std::thread thread_;
};

class Client {
 public:
  explicit Client(ClientOptions options);

  grpc::Status UploadModel(const v1::UploadModelRequest& request, v1::Model* model);
  grpc::Status GetModel(const std::string& model_id, v1::Model* model);
  grpc::Status CreateSession(const v1::CreateSessionRequest& request, v1::Session* session);
  grpc::Status GetSession(const std::string& session_id, v1::Session* session);
  grpc::Status ListSessions(int page_size, const std::string& page_token, v1::ListSessionsResponse* response);
  grpc::Status DeleteSession(const std::string& session_id);
  grpc::Status ResetPose(const v1::ResetPoseRequest& request, v1::Session* session);
  grpc::Status GetOverlay(const std::string& session_id, v1::Overlay* overlay);
  grpc::Status LocalizeFrame(const v1::Frame& frame, v1::Localization* result);
  // grpc.health.v1 Check; *serving true for SERVING. `service` "" is the server.
  grpc::Status Health(const std::string& service, bool* serving);
  // Connects the channel now (it connects lazily on the first call
  // otherwise); false when not connected within `timeout`.
  bool WaitForConnected(std::chrono::milliseconds timeout);

  std::unique_ptr<RobotStream> OpenRobotStream(const RobotStreamOptions& options = {});

  const ClientOptions& options() const { return options_; }
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }
  // Adds the token and the deadline to a context (for calls made directly on stub()).
  void Prepare(grpc::ClientContext* context, bool with_deadline = true) const;
  v1::Localizer::Stub& stub() { return *stub_; }

 private:
  ClientOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::shared_ptr<v1::Localizer::Stub> stub_;
};

}  // namespace ulysse
