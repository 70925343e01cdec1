# PostgreSQL 15, three ulysse-server replicas and HAProxy in front, on one
# Docker host. From the repository root:
#   docker compose -f deploy/compose.yaml up --build
# Robots and the CLI talk to the proxy: ulysse health --server 127.0.0.1:50051
# Tokens: copy deploy/tokens.example.yaml to deploy/tokens.yaml and edit it.
name: ulysse

x-replica: &replica
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  image: ulysse-server:latest
  restart: unless-stopped
  environment:
    PGPASSWORD: ${ULYSSE_PG_PASSWORD:-change-me}
  volumes:
    - ./replica.yaml:/etc/ulysse/replica.yaml:ro
    - ./tokens.yaml:/etc/ulysse/tokens.yaml:ro
  depends_on:
    postgres:
      condition: service_healthy
  # SIGTERM drains (in-flight frames answered, leases released); give it the grace.
  stop_grace_period: 15s

services:
  postgres:
    image: postgres:15-bookworm
    restart: unless-stopped
    environment:
      POSTGRES_USER: ulysse
      POSTGRES_DB: ulysse
      POSTGRES_PASSWORD: ${ULYSSE_PG_PASSWORD:-change-me}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "ulysse", "-d", "ulysse"]
      interval: 2s
      timeout: 2s
      retries: 30

  replica-1:
    <<: *replica
    command: ["--config", "/etc/ulysse/replica.yaml", "--replica-id", "replica-1"]
  replica-2:
    <<: *replica
    command: ["--config", "/etc/ulysse/replica.yaml", "--replica-id", "replica-2"]
  replica-3:
    <<: *replica
    command: ["--config", "/etc/ulysse/replica.yaml", "--replica-id", "replica-3"]

  proxy:
    image: haproxy:2.6-bookworm
    restart: unless-stopped
    # Debian's haproxy 2.6 runs the same file on a machine (deploy/systemd).
    volumes:
      - ./haproxy/haproxy.cfg:/usr/local/etc/haproxy/haproxy.cfg:ro
    environment:
      ULYSSE_PROXY_BIND: 0.0.0.0:50051
      ULYSSE_PROXY_STATS: 0.0.0.0:8404
    ports:
      - "50051:50051"
      - "127.0.0.1:8404:8404"
    depends_on:
      - replica-1
      - replica-2
      - replica-3

volumes:
  pgdata:
