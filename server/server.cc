#include "server/server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/core.hpp>

#include <unistd.h>

#include "core/base/error.h"
#include "server/log.h"
#include "server/postgres_storage.h"
#include "server/sqlite_storage.h"

namespace ulysse::server {
namespace {

std::string ReadFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(what + ": cannot read '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The default --replica-id: host name and port (the process id when the
// port is chosen by the kernel, which is only known once bound).
std::string DefaultReplicaId(const std::string& listen_address) {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "localhost");
  const std::string port = listen_address.substr(listen_address.rfind(':') + 1);
  return std::string(host) + ":" + (port == "0" ? "pid" + std::to_string(getpid()) : port);
}

}  // namespace

Server::Server(ServerConfig config) : config_(std::move(config)) {}

Server::~Server() {
  Shutdown();
  if (leases_) leases_->Stop();  // its callback reaches into service_
}

void Server::Start() {
  if (!config_.tokens_file.empty()) auth_ = Authenticator::FromFile(config_.tokens_file);
  // The workers already run one frame per core; OpenCV's own thread pool on
  // top would only oversubscribe the cores and add latency.
  cv::setNumThreads(1);

  PostgresStorage* postgres = nullptr;
  if (config_.store.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(config_.data_dir, ec);
    if (ec) throw Error("--data-dir: cannot create '" + config_.data_dir + "': " + ec.message());
    SqliteOptions sqlite;
    sqlite.synchronous_full = config_.sync_full;
    sqlite.history_size = config_.history_size;
    storage_ = std::make_unique<SqliteStorage>(std::filesystem::path(config_.data_dir) / "ulysse.db", sqlite);
  } else {
    PostgresOptions pg;
    pg.replica_id = config_.replica_id.empty() ? DefaultReplicaId(config_.listen_address) : config_.replica_id;
    pg.lease = std::chrono::milliseconds(config_.lease_ms);
    pg.history_size = config_.history_size;
    pg.connect_timeout = std::chrono::milliseconds(static_cast<int64_t>(config_.store_connect_timeout_s * 1000));
    auto store = std::make_unique<PostgresStorage>(config_.store, pg);
    postgres = store.get();
    storage_ = std::move(store);
  }
  pool_ = std::make_unique<WorkerPool>(config_.EffectiveWorkers(), config_.max_queued_tasks);
  ServiceOptions options;
  options.max_sessions = config_.max_sessions;
  options.max_model_bytes = config_.max_model_bytes;
  options.history_size = config_.history_size;
  options.image.max_width = config_.max_image_width;
  options.image.max_height = config_.max_image_height;
  service_ = std::make_unique<SessionService>(storage_.get(), &metrics_, options);
  if (postgres) {
    LeaseOptions lease;
    lease.lease = std::chrono::milliseconds(config_.lease_ms);
    lease.renew = std::chrono::milliseconds(config_.lease_renew_ms);
    SessionService* service = service_.get();
    leases_ = std::make_unique<SessionLeases>(
        postgres, lease, [service](const std::string& id, int64_t epoch) { service->ForgetRuntime(id, epoch); });
    service_->UseLeases(leases_.get());
  }
  grpc_service_ = std::make_unique<GrpcService>(service_.get(), pool_.get(), &auth_, &metrics_,
                                                config_.max_pending_per_stream, config_.max_queue_wait_ms);

  std::shared_ptr<grpc::ServerCredentials> creds;
  if (!config_.tls_cert.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back(
        {ReadFile(config_.tls_key, "--tls-key"), ReadFile(config_.tls_cert, "--tls-cert")});
    if (!config_.tls_client_ca.empty()) {
      ssl.pem_root_certs = ReadFile(config_.tls_client_ca, "--tls-client-ca");
      ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
    }
    creds = grpc::SslServerCredentials(ssl);
  } else {
    creds = grpc::InsecureServerCredentials();
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config_.listen_address, creds, &port_);
  builder.RegisterService(grpc_service_.get());
  builder.SetMaxReceiveMessageSize(static_cast<int>(config_.max_message_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(config_.max_message_bytes));
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) throw Error("--listen-address: cannot listen on '" + config_.listen_address + "'");
  server_->GetHealthCheckService()->SetServingStatus(true);
  server_->GetHealthCheckService()->SetServingStatus("ulysse.v1.Localizer", true);

  if (!config_.metrics_address.empty()) {
    try {
      metrics_.Expose(config_.metrics_address);
    } catch (const std::exception& e) {
      throw Error("--metrics-address: cannot serve on '" + config_.metrics_address + "': " + e.what());
    }
  }
  const std::string host = config_.listen_address.substr(0, config_.listen_address.rfind(':'));
  LogInfo("listening", {{"address", host + ":" + std::to_string(port_)},
                        {"port", port_},
                        {"workers", config_.EffectiveWorkers()},
                        {"tls", !config_.tls_cert.empty()},
                        {"auth", auth_.enabled()},
                        {"data_dir", config_.store.empty() ? config_.data_dir : ""},
                        {"store", postgres ? postgres->display() : "sqlite"},
                        {"replica", postgres ? postgres->replica_id() : ""},
                        {"metrics", config_.metrics_address},
                        {"metrics_port", metrics_.port()}});
}

void Server::Shutdown() {
  std::lock_guard lock(shutdown_mutex_);
  if (stopped_ || !server_) return;
  stopped_ = true;
  const auto t0 = std::chrono::steady_clock::now();
  LogInfo("shutdown_started", {{"open_streams", grpc_service_->OpenStreams()}, {"queued", pool_->Queued()}});
  server_->GetHealthCheckService()->SetServingStatus(false);
  grpc_service_->StartDraining();
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(config_.shutdown_grace_s * 1000));
  // Our calls end by themselves (streams once their in-flight frames are
  // answered); wait for that, bounded by the grace period.
  const bool drained = grpc_service_->WaitForCalls(deadline);
  // Then shut gRPC down with no further grace. Passing the grace deadline
  // here instead would make every shutdown with a client still connected
  // (idle, no call) last seconds: grpc 1.51 sends the GOAWAY of its
  // graceful close but its ping/final GOAWAY exchange stalls ~5 s while this
  // thread blocks in Shutdown. Past this deadline gRPC cancels what is left
  // (only calls of other services, e.g. health Watch, or a stream that
  // overran the grace) and closes the connections.
  server_->Shutdown(std::chrono::system_clock::now());
  pool_->Shutdown();
  if (leases_) {
    // Once the last commit is durable, free the sessions for the other
    // replicas to take over at once instead of after a lease period.
    try {
      storage_->CommitFrame({});
    } catch (const std::exception& e) {
      LogWarn("shutdown_commits_failed", {{"what", e.what()}});
    }
    leases_->ReleaseAll();
  }
  const StorageStats stats = storage_->Stats();
  storage_.reset();  // the committer writes what is queued, then closes
  LogInfo("shutdown_done",
          {{"drained", drained},
           {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
           {"commits", stats.commits},
           {"transactions", stats.transactions}});
}

}  // namespace ulysse::server
