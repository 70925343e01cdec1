#pragma once
// ulysse-server's configuration: a YAML file (--config) overridden by flags.
// Keys of the file are the flag names with '_' for '-' (listen_address, ...).
#include <cstdint>
#include <string>
#include <vector>

namespace ulysse::server {

struct ServerConfig {
  std::string listen_address = "127.0.0.1:50051";
  std::string data_dir = "./ulysse-data";
  int worker_threads = 0;            // 0: the number of cores
  int max_queued_tasks = 256;        // frames waiting for a worker; more: RESOURCE_EXHAUSTED
  double max_queue_wait_ms = 50;     // a frame that would wait longer behind other robots' work is shed (RESOURCE_EXHAUSTED)
  int max_pending_per_stream = 16;   // frames of one stream in flight at most
  int64_t max_message_bytes = 16 << 20;
  int max_image_width = 8192;
  int max_image_height = 8192;
  int64_t max_model_bytes = 64 << 20;
  int max_sessions = 10000;
  int history_size = 64;             // stored results per session
  bool sync_full = true;             // SQLite synchronous=FULL (power-loss safe) or NORMAL
  std::string tls_cert;              // PEM; with tls_key enables TLS
  std::string tls_key;
  std::string tls_client_ca;         // PEM; set: clients must present a certificate it signed
  std::string tokens_file;           // empty: no authentication (every caller is admin)
  std::string metrics_address;       // "127.0.0.1:9464"; empty: no metrics endpoint
  double shutdown_grace_s = 10;      // in-flight work gets this long after SIGTERM
  std::string log_level = "info";
  // Several replicas, one fleet: a shared PostgreSQL store instead of SQLite
  // in data_dir, and the leases by which replicas own sessions.
  std::string store;                 // "postgresql://USER@HOST:PORT/DB"; empty: SQLite in data_dir
  std::string replica_id;            // owner name in leases; empty: host name and port
  int lease_ms = 2000;               // a session whose replica died is taken over within this
  int lease_renew_ms = 500;
  double store_connect_timeout_s = 30;  // at start, wait this long for the store

  int EffectiveWorkers() const;
};

// Parses argv (flags and --config FILE) into *config. Returns false when the
// program should exit with *exit_code (--help printed: 0; a bad flag,
// printed: 2). Throws ulysse::Error on a bad file or value.
bool ParseServerConfig(int argc, const char* const* argv, ServerConfig* config, int* exit_code);
// The YAML file alone, onto *config.
void LoadServerConfigFile(const std::string& path, ServerConfig* config);

}  // namespace ulysse::server
