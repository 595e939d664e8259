# syntax=docker/dockerfile:1
# Multi-stage build: compile in the Rust image, run in a slim Debian with only the binary.
# SQLite is compiled into the binary (sqlx's bundled libsqlite3), so the runtime needs no libraries
# beyond glibc; the HEALTHCHECK uses the binary's own `healthcheck` subcommand, so no curl either.

FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
# Build dependencies first so source edits do not rebuild them.
COPY Cargo.toml Cargo.lock build.rs ./
COPY benches benches
RUN mkdir src && echo 'fn main() {}' > src/main.rs && echo '' > src/lib.rs \
    && mkdir migrations \
    && cargo build --release --locked --bin mupqbaf || true
COPY src src
COPY migrations migrations
COPY migrations-postgres migrations-postgres
COPY templates templates
# Touch so cargo sees the real sources as newer than the placeholder build.
RUN touch src/main.rs src/lib.rs && cargo build --release --locked --bin mupqbaf \
    && cp target/release/mupqbaf /mupqbaf

FROM debian:bookworm-slim
RUN groupadd --system --gid 10001 mupqbaf \
    && useradd --system --uid 10001 --gid mupqbaf --home-dir /data --shell /usr/sbin/nologin mupqbaf \
    && mkdir -p /data && chown mupqbaf:mupqbaf /data
COPY --from=build /mupqbaf /usr/local/bin/mupqbaf
ENV MUPQBAF_DATABASE=/data/mupqbaf.db \
    MUPQBAF_LISTEN=0.0.0.0:8080 \
    MUPQBAF_LOG_FORMAT=json
VOLUME ["/data"]
USER mupqbaf:mupqbaf
EXPOSE 8080
HEALTHCHECK --interval=30s --timeout=5s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/mupqbaf", "healthcheck"]
# The image listens on 0.0.0.0: give it API keys (docs/OPERATIONS.md, "API keys"), e.g.
#   docker run -v $PWD/keys.json:/etc/mupqbaf/keys.json:ro -e MUPQBAF_API_KEYS=/etc/mupqbaf/keys.json ...
# SIGTERM (docker stop) shuts down gracefully, finishing in-flight requests.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/mupqbaf"]
CMD ["serve"]
