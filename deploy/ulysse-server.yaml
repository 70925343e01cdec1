# Example ulysse-server configuration (ulysse-server --config deploy/ulysse-server.yaml).
# Keys are the flags' names with '_' (docs/api.md, "Server configuration").
listen_address: 127.0.0.1:50051
data_dir: /var/lib/ulysse
worker_threads: 0            # number of cores
max_queued_tasks: 256
max_pending_per_stream: 16
max_message_bytes: 16777216
max_sessions: 10000
history_size: 64
sync_full: true
tokens_file: /etc/ulysse/tokens.yaml
metrics_address: 127.0.0.1:9464
shutdown_grace_s: 10
log_level: info
