#include "ulysse/client.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "grpc/health/v1/health.grpc.pb.h"

namespace ulysse {

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace {

// load("relative/path.cao") directives of a .cao text, in order.
std::vector<std::string> CaoIncludes(const std::string& text) {
  static const std::regex kLoad(R"(load\s*\(\s*\"([^\"]+)\"\s*\))");
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::smatch m;
    if (std::regex_search(line, m, kLoad)) out.push_back(m[1]);
  }
  return out;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

v1::UploadModelRequest ModelRequestFromFile(const std::string& path, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path main(path);
  v1::UploadModelRequest request;
  request.set_name(name.empty() ? main.stem().string() : name);
  const std::string ext = Lower(main.extension().string());
  auto* first = request.add_files();
  first->set_path(main.filename().string());
  first->set_content(ReadFileBytes(path));
  if (ext == ".obj") {
    request.set_format(v1::MODEL_FORMAT_OBJ);
    return request;
  }
  if (ext != ".cao") throw std::runtime_error(path + ": a model is a .cao or an .obj file");
  request.set_format(v1::MODEL_FORMAT_CAO);
  // Includes are relative to the including file; names are relative to the
  // main file's folder (as the server resolves them).
  std::set<std::string> seen{first->path()};
  std::vector<std::pair<fs::path, std::string>> todo{{fs::path(first->path()), first->content()}};
  while (!todo.empty()) {
    auto [rel, text] = todo.back();
    todo.pop_back();
    for (const std::string& inc : CaoIncludes(text)) {
      const fs::path inc_rel = (rel.parent_path() / inc).lexically_normal();
      if (!seen.insert(inc_rel.generic_string()).second) continue;
      const fs::path on_disk = main.parent_path() / inc_rel;
      auto* f = request.add_files();
      f->set_path(inc_rel.generic_string());
      f->set_content(ReadFileBytes(on_disk.string()));
      todo.emplace_back(inc_rel, f->content());
    }
  }
  return request;
}

Client::Client(ClientOptions options) : options_(std::move(options)) {
  std::shared_ptr<grpc::ChannelCredentials> creds;
  const bool tls = options_.tls || !options_.tls_root_ca_pem.empty() || !options_.tls_client_cert_pem.empty();
  if (tls) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = options_.tls_root_ca_pem;
    ssl.pem_cert_chain = options_.tls_client_cert_pem;
    ssl.pem_private_key = options_.tls_client_key_pem;
    creds = grpc::SslCredentials(ssl);
  } else {
    creds = grpc::InsecureChannelCredentials();
  }
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, static_cast<int>(options_.keepalive_time.count()));
  args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, static_cast<int>(options_.keepalive_timeout.count()));
  args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  args.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  args.SetMaxReceiveMessageSize(options_.max_message_bytes);
  args.SetMaxSendMessageSize(options_.max_message_bytes);
  // Reconnect quickly after a server restart.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 1000);
  if (!options_.tls_server_name.empty()) args.SetSslTargetNameOverride(options_.tls_server_name);
  if (options_.retry_unavailable) {
    args.SetServiceConfigJSON(R"({"methodConfig": [{
      "name": [{"service": "ulysse.v1.Localizer"}, {"service": "grpc.health.v1.Health"}],
      "retryPolicy": {"maxAttempts": 4, "initialBackoff": "0.1s", "maxBackoff": "1s",
                      "backoffMultiplier": 2, "retryableStatusCodes": ["UNAVAILABLE", "ABORTED"]}}]})");
  }
  channel_ = grpc::CreateCustomChannel(options_.target, creds, args);
  stub_ = std::make_shared<v1::Localizer::Stub>(channel_);
}

void Client::Prepare(grpc::ClientContext* context, bool with_deadline) const {
  if (!options_.token.empty()) context->AddMetadata("authorization", "Bearer " + options_.token);
  if (with_deadline) context->set_deadline(std::chrono::system_clock::now() + options_.deadline);
}

#define ULYSSE_UNARY(call, request, response) \
  grpc::ClientContext context;                 \
  Prepare(&context);                           \
  return stub_->call(&context, request, response)
// A call about one session: routed by the proxy as that robot's frames are.
#define ULYSSE_SESSION_UNARY(call, request, response, session_id) \
  grpc::ClientContext context;                                     \
  Prepare(&context);                                               \
  context.AddMetadata("x-robot-id", session_id);                   \
  return stub_->call(&context, request, response)

grpc::Status Client::UploadModel(const v1::UploadModelRequest& request, v1::Model* model) {
  ULYSSE_UNARY(UploadModel, request, model);
}
grpc::Status Client::GetModel(const std::string& model_id, v1::Model* model) {
  v1::GetModelRequest request;
  request.set_model_id(model_id);
  ULYSSE_UNARY(GetModel, request, model);
}
grpc::Status Client::CreateSession(const v1::CreateSessionRequest& request, v1::Session* session) {
  ULYSSE_SESSION_UNARY(CreateSession, request, session, request.session_id());
}
grpc::Status Client::GetSession(const std::string& session_id, v1::Session* session) {
  v1::GetSessionRequest request;
  request.set_session_id(session_id);
  ULYSSE_SESSION_UNARY(GetSession, request, session, session_id);
}
grpc::Status Client::ListSessions(int page_size, const std::string& page_token, v1::ListSessionsResponse* response) {
  v1::ListSessionsRequest request;
  request.set_page_size(page_size);
  request.set_page_token(page_token);
  ULYSSE_UNARY(ListSessions, request, response);
}
grpc::Status Client::DeleteSession(const std::string& session_id) {
  v1::DeleteSessionRequest request;
  request.set_session_id(session_id);
  v1::DeleteSessionResponse response;
  ULYSSE_SESSION_UNARY(DeleteSession, request, &response, session_id);
}
grpc::Status Client::ResetPose(const v1::ResetPoseRequest& request, v1::Session* session) {
  ULYSSE_SESSION_UNARY(ResetPose, request, session, request.session_id());
}
grpc::Status Client::GetOverlay(const std::string& session_id, v1::Overlay* overlay) {
  v1::GetOverlayRequest request;
  request.set_session_id(session_id);
  ULYSSE_SESSION_UNARY(GetOverlay, request, overlay, session_id);
}
grpc::Status Client::LocalizeFrame(const v1::Frame& frame, v1::Localization* result) {
  ULYSSE_SESSION_UNARY(LocalizeFrame, frame, result, frame.session_id());
}
#undef ULYSSE_UNARY
#undef ULYSSE_SESSION_UNARY

grpc::Status Client::Health(const std::string& service, bool* serving) {
  auto stub = grpc::health::v1::Health::NewStub(channel_);
  grpc::ClientContext context;
  Prepare(&context);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  grpc::Status s = stub->Check(&context, request, &response);
  *serving = s.ok() && response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
  return s;
}

bool Client::WaitForConnected(std::chrono::milliseconds timeout) {
  return channel_->WaitForConnected(std::chrono::system_clock::now() + timeout);
}

std::unique_ptr<RobotStream> Client::OpenRobotStream(const RobotStreamOptions& options) {
  auto prepare = [this](grpc::ClientContext* c) { Prepare(c, /*with_deadline=*/false); };
  return std::unique_ptr<RobotStream>(new RobotStream(channel_, stub_, prepare, options));
}

// ---------------------------------------------------------------- RobotStream

namespace {
// A frame refused with these was not processed by this replica, and another
// (or this one, a moment later) may: reconnect and send it again.
bool RefusedHere(int code) {
  return code == static_cast<int>(grpc::StatusCode::UNAVAILABLE) ||
         code == static_cast<int>(grpc::StatusCode::ABORTED);
}

// The answer a frame skipped by the stream gets (skip_when_over_capacity).
v1::Localization SkippedAnswer(const v1::Frame& frame) {
  v1::Localization r;
  r.set_session_id(frame.session_id());
  r.set_sequence(frame.sequence());
  r.mutable_error()->set_code(static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED));
  r.mutable_error()->set_message("skipped by the client: the server was over capacity and a newer frame waited");
  return r;
}

bool Retryable(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::INTERNAL:
    case grpc::StatusCode::UNKNOWN:
    case grpc::StatusCode::ABORTED:
    case grpc::StatusCode::CANCELLED:
      return true;
    default:
      return false;
  }
}
}  // namespace

RobotStream::RobotStream(std::shared_ptr<grpc::Channel> channel, std::shared_ptr<v1::Localizer::Stub> stub,
                         std::function<void(grpc::ClientContext*)> prepare, RobotStreamOptions options)
    : channel_(std::move(channel)), stub_(std::move(stub)), prepare_(std::move(prepare)), options_(options) {
  thread_ = std::thread([this] { Run(); });
}

RobotStream::~RobotStream() { Close(); }

bool RobotStream::Send(v1::Frame frame) {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [&] {
    return failed_ || closing_ || static_cast<int>(unanswered_.size()) < options_.max_in_flight;
  });
  if (failed_ || closing_) return false;
  unanswered_.push_back({std::make_shared<const v1::Frame>(std::move(frame)), false});
  ++stats_.sent;
  writer_cv_.notify_one();
  return true;
}

bool RobotStream::Next(v1::Localization* result, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return !results_.empty() || failed_ || closing_; });
  if (results_.empty()) return false;
  *result = std::move(results_.front());
  results_.pop_front();
  return true;
}

bool RobotStream::WaitAnswered(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  // Closing abandons the unanswered frames: no answer is coming.
  cv_.wait_for(lock, timeout, [&] { return unanswered_.empty() || failed_ || closing_; });
  return unanswered_.empty();
}

void RobotStream::Close() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
    // Run sets context_ under this lock and only while !closing_, so either
    // the current call is cancelled here (TryCancel before the call starts
    // still cancels it) or Run sees closing_ before its next blocking call.
    if (context_) context_->TryCancel();
  }
  cv_.notify_all();
  writer_cv_.notify_all();
  // Not under mutex_ (Run needs it to finish); join_mutex_ because two
  // threads closing at once (an explicit Close and the destructor) must not
  // both join: the second waits until the first has.
  std::lock_guard join_lock(join_mutex_);
  if (thread_.joinable()) thread_.join();
}

grpc::Status RobotStream::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

RobotStreamStats RobotStream::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void RobotStream::Run() {
  auto backoff = options_.reconnect_initial;
  auto last_success = std::chrono::steady_clock::now();
  bool first = true;
  // WaitForConnected cannot be interrupted: wait in short slices, checking
  // closing_ between them, so that Close is not held up by a long backoff
  // (reconnect_max, up to give_up, is the user's to choose).
  const auto wait_connected = [&](std::chrono::milliseconds timeout) {
    constexpr std::chrono::milliseconds kSlice{50};
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      {
        std::lock_guard lock(mutex_);
        if (closing_) return false;
      }
      // At least one try, even with a zero backoff: it is what starts connecting.
      const auto left = std::max(std::chrono::steady_clock::duration::zero(),
                                 deadline - std::chrono::steady_clock::now());
      const auto slice = std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::min<std::chrono::steady_clock::duration>(left, kSlice));
      if (channel_->WaitForConnected(std::chrono::system_clock::now() + slice)) return true;
      if (std::chrono::steady_clock::now() >= deadline) return false;
    }
  };
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (closing_) return;
    }
    // Wait for the server (it may be restarting), a backoff step at a time.
    if (!wait_connected(backoff)) {
      {
        std::lock_guard lock(mutex_);
        if (closing_) return;
      }
      if (std::chrono::steady_clock::now() - last_success > options_.give_up) {
        std::lock_guard lock(mutex_);
        failed_ = true;
        status_ = grpc::Status(grpc::StatusCode::UNAVAILABLE, "gave up: cannot connect to the server");
        cv_.notify_all();
        return;
      }
      backoff = std::min(options_.reconnect_max, backoff * 2);
      continue;
    }
    std::string robot_id = options_.session_id;
    if (robot_id.empty()) {
      // The proxy routes the stream by it: known once the first frame is.
      std::unique_lock lock(mutex_);
      writer_cv_.wait(lock, [&] { return closing_ || !unanswered_.empty(); });
      if (closing_) return;
      robot_id = unanswered_.front().frame->session_id();
    }
    grpc::ClientContext context;
    prepare_(&context);
    context.AddMetadata("x-robot-id", robot_id);
    {
      std::lock_guard lock(mutex_);
      if (closing_) return;
      context_ = &context;
      if (!first) {
        ++stats_.reconnects;
        stats_.resent += static_cast<int64_t>(written_on_connection_);
      }
      written_on_connection_ = 0;
    }
    first = false;
    auto rw = stub_->Localize(&context);
    std::atomic<bool> reader_done{false};
    std::atomic<bool> got_reply{false};
    std::thread reader([&] {
      v1::Localization r;
      while (rw->Read(&r)) {
        if (r.has_error() && RefusedHere(r.error().code())) {
          // Not an answer: this frame and the ones after it go again, on a new call.
          {
            std::lock_guard lock(mutex_);
            ++stats_.refused_retried;
          }
          context.TryCancel();
          break;
        }
        got_reply = true;
        std::unique_lock lock(mutex_);
        if (r.has_error() && r.error().code() == static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED)) {
          over_capacity_ = options_.skip_when_over_capacity;
        } else if (!r.has_error()) {
          over_capacity_ = false;  // processed: the server has room again
        }
        // Results come in write order; match by sequence to be safe. Frames
        // skipped before this one are answered first, in their order.
        std::vector<v1::Localization> answers;
        while (!unanswered_.empty() && unanswered_.front().frame->sequence() != r.sequence()) {
          if (unanswered_.front().skipped) answers.push_back(SkippedAnswer(*unanswered_.front().frame));
          unanswered_.pop_front();
          if (written_on_connection_ > 0) --written_on_connection_;
        }
        if (!unanswered_.empty()) {
          unanswered_.pop_front();
          if (written_on_connection_ > 0) --written_on_connection_;
        }
        answers.push_back(std::move(r));
        for (v1::Localization& a : answers) {
          ++stats_.answered;
          if (options_.on_result) {
            lock.unlock();
            options_.on_result(std::move(a));
            lock.lock();
          } else {
            results_.push_back(std::move(a));
          }
        }
        r.Clear();
        cv_.notify_all();
        writer_cv_.notify_all();  // over capacity, the writer waits for this answer
      }
      reader_done = true;
      std::lock_guard lock(mutex_);
      cv_.notify_all();
      writer_cv_.notify_all();
    });
    // Writer: everything unanswered, in order, then new frames as they come.
    bool write_failed = false;
    for (;;) {
      std::shared_ptr<const v1::Frame> next;
      {
        std::unique_lock lock(mutex_);
        // Over capacity, one frame in flight at a time: a written frame not
        // yet answered holds the next back.
        const auto in_flight = [&] {
          for (size_t i = 0; i < written_on_connection_; ++i) {
            if (!unanswered_[i].skipped) return true;
          }
          return false;
        };
        writer_cv_.wait(lock, [&] {
          return closing_ || reader_done ||
                 (written_on_connection_ < unanswered_.size() && (!over_capacity_ || !in_flight()));
        });
        if (closing_ || reader_done) break;
        // Over capacity: of the frames not yet written, only the newest goes.
        while (over_capacity_ && unanswered_.size() - written_on_connection_ >= 2) {
          unanswered_[written_on_connection_].skipped = true;
          ++written_on_connection_;
          ++stats_.skipped;
        }
        while (written_on_connection_ < unanswered_.size() && unanswered_[written_on_connection_].skipped) {
          ++written_on_connection_;  // skipped before a reconnection: still not written
        }
        if (written_on_connection_ >= unanswered_.size()) continue;
        next = unanswered_[written_on_connection_].frame;
        ++written_on_connection_;
        ++stats_.written;
      }
      if (!rw->Write(*next)) {
        write_failed = true;
        break;
      }
    }
    bool closing;
    {
      std::lock_guard lock(mutex_);
      closing = closing_;
    }
    if (closing || write_failed) {
      // Cancel (Close did already; again is harmless), no WritesDone: the
      // unanswered frames are abandoned, and a half-close is a blocking call
      // that a peer which stopped reading could hold (flow control).
      // Cancelling ends the reader's Read and makes Finish return.
      context.TryCancel();
    }
    reader.join();
    const grpc::Status s = rw->Finish();
    {
      std::lock_guard lock(mutex_);
      context_ = nullptr;
      if (closing_) return;
    }
    if (got_reply) {
      last_success = std::chrono::steady_clock::now();
      backoff = options_.reconnect_initial;
    }
    if (!Retryable(s.error_code()) && !s.ok()) {
      std::lock_guard lock(mutex_);
      failed_ = true;
      status_ = s;
      cv_.notify_all();
      return;
    }
    if (std::chrono::steady_clock::now() - last_success > options_.give_up) {
      std::lock_guard lock(mutex_);
      failed_ = true;
      status_ = grpc::Status(grpc::StatusCode::UNAVAILABLE,
                             "gave up reconnecting: " + (s.ok() ? std::string("stream ended") : s.error_message()));
      cv_.notify_all();
      return;
    }
    std::unique_lock lock(mutex_);
    writer_cv_.wait_for(lock, backoff, [&] { return closing_; });
    backoff = std::min(options_.reconnect_max, backoff * 2);
  }
}

}  // namespace ulysse
