# ulysse-server as one replica of several behind the proxy (compose,
# Kubernetes, systemd). Keys are the flags' names with '_' (docs/api.md,
# "Server configuration"); flags override them (compose and Kubernetes pass
# --store and --replica-id). The store's password comes from the
# environment (PGPASSWORD, read by libpq), never from this file.
listen_address: 0.0.0.0:50051
metrics_address: 0.0.0.0:9464
store: postgresql://ulysse@postgres:5432/ulysse
lease_ms: 2000          # a dead replica's robots resume elsewhere within this (plus a retry)
lease_renew_ms: 500
store_connect_timeout_s: 60
history_size: 64
worker_threads: 0
max_queue_wait_ms: 50
shutdown_grace_s: 10    # the drain; Kubernetes' terminationGracePeriodSeconds covers it
tokens_file: /etc/ulysse/tokens.yaml
log_level: info
