# ulysse-server in a pod (mounted from the ConfigMap ulysse-config); the
# deployment adds --replica-id (the pod's name). PGPASSWORD and the tokens
# come from the Secret ulysse-secrets.
listen_address: 0.0.0.0:50051
metrics_address: 0.0.0.0:9464
store: postgresql://ulysse@postgres.ulysse.svc.cluster.local:5432/ulysse?sslmode=prefer
lease_ms: 2000
lease_renew_ms: 500
store_connect_timeout_s: 60
history_size: 64
max_queue_wait_ms: 50
shutdown_grace_s: 10
tokens_file: /etc/ulysse/secrets/tokens.yaml
log_level: info
