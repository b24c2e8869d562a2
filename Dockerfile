# Multi-stage build of the release binary. Docker cannot run on the build
# machines, so tests/it/docker_context.rs rebuilds this first stage's context by
# hand (the COPY sources, less .dockerignore) and checks that the crate compiles
# from exactly that; keep the two in step.
#
# The build image is pinned to the crate's rust-version (Cargo.toml).
FROM rust:1.95-bookworm AS build
WORKDIR /src
# The whole checkout: every file the crate reads (sources, worlds/, assets/,
# proto/, migrations/, benches and tests its manifest names). .dockerignore keeps
# out target/, .git/ and local databases.
COPY . .
RUN cargo build --release --locked --bin pathlab && strip target/release/pathlab

# The runtime: Debian's C runtime and the binary, nothing else (no shell tool is
# needed: the health check is the binary's own `pathlab health`).
FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --home-dir /data pathlab \
    && mkdir -p /data && chown pathlab /data
COPY --from=build /src/target/release/pathlab /usr/local/bin/pathlab
USER pathlab
WORKDIR /data
VOLUME ["/data"]
EXPOSE 8080 50051
HEALTHCHECK --interval=30s --timeout=5s --start-period=5s \
    CMD ["pathlab", "health", "--url", "http://127.0.0.1:8080"]
ENTRYPOINT ["pathlab"]
CMD ["serve", "--http", "0.0.0.0:8080", "--grpc", "0.0.0.0:50051", "--db", "/data/pathlab.db"]
