# Multi-stage build of the release binary. Docker cannot run on the build
# machines, so this file is kept simple and in step with the README.
FROM rust:1-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock build.rs ./
COPY src src
COPY worlds worlds
COPY proto proto
COPY migrations migrations
COPY benches benches
COPY tests tests
RUN cargo build --release --locked --bin pathlab

FROM debian:bookworm-slim
RUN apt-get update && apt-get install -y --no-install-recommends curl \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --home-dir /data pathlab \
    && mkdir -p /data && chown pathlab /data
COPY --from=build /src/target/release/pathlab /usr/local/bin/pathlab
USER pathlab
WORKDIR /data
VOLUME ["/data"]
EXPOSE 8080 50051
HEALTHCHECK --interval=30s --timeout=3s --start-period=5s \
    CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1
ENTRYPOINT ["pathlab"]
CMD ["serve", "--http", "0.0.0.0:8080", "--grpc", "0.0.0.0:50051", "--db", "/data/pathlab.db"]
