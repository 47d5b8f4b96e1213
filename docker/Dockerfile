# Multi-stage build of the rrtformer planning service.
# Build from the repository root:  docker build -f docker/Dockerfile -t rrtformer:0.1.0 .
# (.dockerignore keeps target/, vendor/, .git and training data out of the
# context; the build stage fetches the ONNX Runtime wheel for its own
# architecture, x86_64 or aarch64.)
# (Not built on the development machines, which run no Docker engine.)

FROM rust:1-bookworm AS build
WORKDIR /src
# Dependencies first, for layer caching.
COPY Cargo.toml Cargo.lock ./
RUN mkdir src && echo 'fn main() {}' > src/main.rs && echo '' > src/lib.rs \
    && cargo build --release --locked || true
COPY . .
RUN touch src/main.rs src/lib.rs && cargo build --release --locked --bin rrtformer
# The ONNX Runtime library for the learned sampler, from PyPI's wheel.
RUN apt-get update && apt-get install -y --no-install-recommends python3-pip \
    && bash scripts/fetch_onnxruntime.sh

FROM debian:bookworm-slim AS runtime
RUN apt-get update \
    && apt-get install -y --no-install-recommends ca-certificates curl \
    && rm -rf /var/lib/apt/lists/* \
    && groupadd --system --gid 10001 rrtformer \
    && useradd --system --uid 10001 --gid 10001 --home /app rrtformer
WORKDIR /app
COPY --from=build /src/target/release/rrtformer /usr/local/bin/rrtformer
COPY --from=build /src/models /app/models
COPY --from=build /src/vendor/onnxruntime/libonnxruntime.so.1.31.1 /usr/local/lib/libonnxruntime.so.1.31.1
COPY --from=build /src/examples /app/examples
# Numeric, so Kubernetes' runAsNonRoot can verify it without /etc/passwd.
USER 10001:10001
ENV RRTFORMER_ADDR=0.0.0.0:8080 \
    RRTFORMER_LOG_FORMAT=json \
    RRTFORMER_MODELS=/app/models/manifest.json \
    RRTFORMER_ONNXRUNTIME=/usr/local/lib/libonnxruntime.so.1.31.1
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=2s --start-period=5s --retries=3 \
    CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1
ENTRYPOINT ["rrtformer"]
CMD ["serve"]
