# Multi-stage build of the release binary. Docker cannot run on the build
# machines, so this file is kept simple and in step with the README.
FROM rust:1-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src src
COPY worlds worlds
COPY benches benches
RUN cargo build --release --locked --bin pathlab

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --home-dir /data pathlab \
    && mkdir -p /data && chown pathlab /data
COPY --from=build /src/target/release/pathlab /usr/local/bin/pathlab
USER pathlab
WORKDIR /data
ENTRYPOINT ["pathlab"]
# The service (issue 4) will make `serve` the default; until then, list the worlds.
CMD ["worlds"]
