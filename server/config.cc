#include "server/config.h"

#include <CLI/CLI.hpp>

#include <thread>

#include "core/base/error.h"
#include "core/io/yaml_util.h"
#include "server/pg_connection.h"

namespace ulysse::server {

int ServerConfig::EffectiveWorkers() const {
  if (worker_threads > 0) return worker_threads;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

namespace {

// One option: its name, where it lives, and how to read it from YAML.
void Bind(CLI::App& app, const std::string& name, std::string* v, const std::string& help) {
  app.add_option("--" + name, *v, help)->capture_default_str();
}
template <typename T>
void BindNum(CLI::App& app, const std::string& name, T* v, const std::string& help) {
  app.add_option("--" + name, *v, help)->capture_default_str();
}


}  // namespace

void LoadServerConfigFile(const std::string& path, ServerConfig* c) {
  const YAML::Node root = io::LoadYamlFile(path);
  if (root.IsNull()) return;
  if (!root.IsMap()) throw io::ErrorAtNode(path, root, "the server config must be a mapping");
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    auto str = [&](std::string* out) { *out = io::ReadString(path, v, key); };
    auto integer = [&](auto* out, long long lo) {
      const double d = io::ReadDouble(path, v, key);
      if (d != static_cast<double>(static_cast<long long>(d)) || d < static_cast<double>(lo)) {
        throw io::ErrorAtNode(path, v, "'" + key + "' must be an integer >= " + std::to_string(lo));
      }
      *out = static_cast<std::remove_pointer_t<decltype(out)>>(d);
    };
    if (key == "listen_address") str(&c->listen_address);
    else if (key == "data_dir") str(&c->data_dir);
    else if (key == "worker_threads") integer(&c->worker_threads, 0);
    else if (key == "max_queued_tasks") integer(&c->max_queued_tasks, 1);
    else if (key == "max_pending_per_stream") integer(&c->max_pending_per_stream, 1);
    else if (key == "max_queue_wait_ms") c->max_queue_wait_ms = io::ReadDouble(path, v, key);
    else if (key == "max_message_bytes") integer(&c->max_message_bytes, 1024);
    else if (key == "max_image_width") integer(&c->max_image_width, 1);
    else if (key == "max_image_height") integer(&c->max_image_height, 1);
    else if (key == "max_model_bytes") integer(&c->max_model_bytes, 1);
    else if (key == "max_sessions") integer(&c->max_sessions, 1);
    else if (key == "history_size") integer(&c->history_size, 1);
    else if (key == "sync_full") {
      try {
        c->sync_full = v.as<bool>();
      } catch (const YAML::Exception&) {
        throw io::ErrorAtNode(path, v, "'sync_full' must be true or false");
      }
    } else if (key == "tls_cert") str(&c->tls_cert);
    else if (key == "tls_key") str(&c->tls_key);
    else if (key == "tls_client_ca") str(&c->tls_client_ca);
    else if (key == "tokens_file") str(&c->tokens_file);
    else if (key == "metrics_address") str(&c->metrics_address);
    else if (key == "shutdown_grace_s") {
      c->shutdown_grace_s = io::ReadDouble(path, v, key);
      if (!(c->shutdown_grace_s >= 0)) throw io::ErrorAtNode(path, v, "'shutdown_grace_s' must be >= 0");
    } else if (key == "log_level") str(&c->log_level);
    else if (key == "store") str(&c->store);
    else if (key == "replica_id") str(&c->replica_id);
    else if (key == "lease_ms") integer(&c->lease_ms, 1);
    else if (key == "lease_renew_ms") integer(&c->lease_renew_ms, 1);
    else if (key == "store_connect_timeout_s") {
      c->store_connect_timeout_s = io::ReadDouble(path, v, key);
      if (!(c->store_connect_timeout_s >= 0)) throw io::ErrorAtNode(path, v, "'store_connect_timeout_s' must be >= 0");
    }
    else throw io::ErrorAtNode(path, kv.first, "unknown key '" + key + "'");
  }
}

bool ParseServerConfig(int argc, const char* const* argv, ServerConfig* config, int* exit_code) {
  ServerConfig c;
  // The file first (flags override it): find --config before CLI11 parses.
  std::string config_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) config_file = argv[i + 1];
    if (a.rfind("--config=", 0) == 0) config_file = a.substr(9);
  }
  if (!config_file.empty()) LoadServerConfigFile(config_file, &c);

  CLI::App app{"ulysse-server: the localization service (gRPC)"};
  std::string ignored;
  app.add_option("--config", ignored, "YAML file with these keys (flags override it)");
  Bind(app, "listen-address", &c.listen_address, "host:port to serve gRPC on");
  Bind(app, "data-dir", &c.data_dir, "directory of the SQLite database");
  BindNum(app, "worker-threads", &c.worker_threads, "vision workers (0: number of cores)");
  BindNum(app, "max-queued-tasks", &c.max_queued_tasks, "queued frames before RESOURCE_EXHAUSTED");
  BindNum(app, "max-pending-per-stream", &c.max_pending_per_stream, "frames in flight per stream");
  BindNum(app, "max-queue-wait-ms", &c.max_queue_wait_ms, "a frame that would wait longer behind other robots' work is shed");
  BindNum(app, "max-message-bytes", &c.max_message_bytes, "largest gRPC message");
  BindNum(app, "max-image-width", &c.max_image_width, "largest frame width");
  BindNum(app, "max-image-height", &c.max_image_height, "largest frame height");
  BindNum(app, "max-model-bytes", &c.max_model_bytes, "largest uploaded model");
  BindNum(app, "max-sessions", &c.max_sessions, "sessions at most");
  BindNum(app, "history-size", &c.history_size, "results kept per session");
  app.add_flag("--sync-full,!--no-sync-full", c.sync_full, "fsync every commit (power-loss safe)");
  Bind(app, "tls-cert", &c.tls_cert, "server certificate (PEM)");
  Bind(app, "tls-key", &c.tls_key, "server private key (PEM)");
  Bind(app, "tls-client-ca", &c.tls_client_ca, "CA (PEM) whose client certificates are required");
  Bind(app, "tokens-file", &c.tokens_file, "YAML tokens file (empty: no authentication)");
  Bind(app, "metrics-address", &c.metrics_address, "host:port of the Prometheus endpoint");
  BindNum(app, "shutdown-grace-s", &c.shutdown_grace_s, "seconds for in-flight work at shutdown");
  Bind(app, "log-level", &c.log_level, "trace, debug, info, warn, error");
  Bind(app, "store", &c.store, "postgresql://USER@HOST:PORT/DB: a PostgreSQL store shared by replicas (empty: SQLite in --data-dir)");
  Bind(app, "replica-id", &c.replica_id, "this replica's name in session leases (default: host name and port)");
  BindNum(app, "lease-ms", &c.lease_ms, "session lease length: a dead replica's robots resume elsewhere within it");
  BindNum(app, "lease-renew-ms", &c.lease_renew_ms, "how often held leases are renewed");
  BindNum(app, "store-connect-timeout-s", &c.store_connect_timeout_s, "at start, wait this long for the store");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    *exit_code = app.exit(e);
    return false;
  }

  if (c.listen_address.empty()) throw Error("--listen-address: must not be empty");
  if (c.worker_threads < 0) throw Error("--worker-threads: must be >= 0");
  if (c.max_queued_tasks < 1) throw Error("--max-queued-tasks: must be >= 1");
  if (c.max_pending_per_stream < 1) throw Error("--max-pending-per-stream: must be >= 1");
  if (!(c.max_queue_wait_ms > 0)) throw Error("--max-queue-wait-ms: must be > 0");
  if (c.history_size < 1) throw Error("--history-size: must be >= 1");
  if (c.max_message_bytes < 1024) throw Error("--max-message-bytes: must be >= 1024");
  if (c.tls_cert.empty() != c.tls_key.empty()) throw Error("--tls-cert and --tls-key go together");
  if (!c.tls_client_ca.empty() && c.tls_cert.empty()) throw Error("--tls-client-ca needs --tls-cert");
  if (c.lease_ms < 100) throw Error("--lease-ms: must be >= 100, got " + std::to_string(c.lease_ms));
  if (c.lease_renew_ms < 10 || c.lease_renew_ms * 2 > c.lease_ms) {
    throw Error("--lease-renew-ms: must be >= 10 and at most half of --lease-ms (" + std::to_string(c.lease_ms) +
                "), got " + std::to_string(c.lease_renew_ms));
  }
  if (!(c.store_connect_timeout_s >= 0)) throw Error("--store-connect-timeout-s: must be >= 0");
  if (!c.store.empty()) ParsePgUri(c.store);  // a malformed URI fails here, with what is wrong
  *config = c;
  return true;
}

}  // namespace ulysse::server
