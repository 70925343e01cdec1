#pragma once
// ulysse-server assembled: storage, worker pool, service, gRPC server with the
// health service and reflection, metrics endpoint, graceful shutdown.
#include <memory>
#include <mutex>

#include <grpcpp/grpcpp.h>

#include "server/auth.h"
#include "server/config.h"
#include "server/grpc_service.h"
#include "server/metrics.h"
#include "server/session_lease.h"
#include "server/session_service.h"
#include "server/storage.h"
#include "server/worker_pool.h"

namespace ulysse::server {

class Server {
 public:
  explicit Server(ServerConfig config);
  ~Server();

  // Opens the store, binds and serves. Throws ulysse::Error on a bad config,
  // an unreadable tokens/TLS file or an address that cannot be bound.
  void Start();
  // The bound port (useful with "127.0.0.1:0").
  int port() const { return port_; }
  // Graceful: NOT_SERVING, refuse new calls, finish in-flight frames and
  // their commits, stop. Bounded by shutdown_grace_s. Idempotent.
  void Shutdown();

  Metrics& metrics() { return metrics_; }

 private:
  ServerConfig config_;
  Metrics metrics_;
  Authenticator auth_;
  std::unique_ptr<Storage> storage_;
  std::unique_ptr<SessionLeases> leases_;  // with a shared store only
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<SessionService> service_;
  std::unique_ptr<GrpcService> grpc_service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::mutex shutdown_mutex_;
  bool stopped_ = false;
};

}  // namespace ulysse::server
