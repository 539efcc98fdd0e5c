# One railstab server with its job store on a named volume.
#   docker compose -f deploy/docker-compose.yml up -d
#   railstab run examples/paper_passive.json --server 127.0.0.1:50051
services:
  railstab:
    build:
      context: ..
      dockerfile: Dockerfile
      target: runtime
    image: railstab:latest
    command: ["--listen", "0.0.0.0:50051", "--workers", "2", "--grace", "20", "--log-level", "info"]
    # Published on the host's loopback only; for remote access add
    # --token-file (a secret) and --tls-cert/--tls-key.
    ports:
      - "127.0.0.1:50051:50051"
    volumes:
      - railstab-data:/data
    # SIGTERM drains: running jobs get --grace seconds, then are recorded
    # INTERRUPTED; compose must wait a little longer than that.
    stop_grace_period: 30s
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "railstab", "health", "--server", "127.0.0.1:50051", "--timeout", "3"]
      interval: 10s
      timeout: 5s
      retries: 3
volumes:
  railstab-data:
