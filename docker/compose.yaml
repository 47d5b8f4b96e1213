# docker compose -f docker/compose.yaml up --build
services:
  rrtformer:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: rrtformer:0.1.0
    ports:
      - "8080:8080"
    environment:
      RRTFORMER_ADDR: "0.0.0.0:8080"
      RRTFORMER_LOG_FORMAT: "json"
      RRTFORMER_WORKERS: "0"          # one planning thread per core
      RRTFORMER_QUEUE_CAPACITY: "64"
      RRTFORMER_MAX_TIME_MS: "10000"
      # RRTFORMER_API_KEYS: "change-me-to-a-long-random-key"
    stop_grace_period: 20s            # > shutdown_grace_ms (15 s)
    restart: unless-stopped
