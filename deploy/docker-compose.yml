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
    command: ["--listen", "0.0.0.0:50051", "--workers", "2", "--grace", "20",
              "--retain-days", "30", "--log-level", "info"]
    # A small init as PID 1 passes SIGTERM on to the server.
    init: true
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
    # The image's HEALTHCHECK (railstab health on 127.0.0.1:50051). With TLS
    # set RAILSTAB_HEALTH_ARGS / RAILSTAB_HEALTH_SERVER (docs/deploy.md):
    # environment:
    #   RAILSTAB_HEALTH_SERVER: localhost:50051
    #   RAILSTAB_HEALTH_ARGS: --ca-cert /run/secrets/ca.pem
volumes:
  railstab-data:
