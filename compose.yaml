# Several replicas on PostgreSQL (docs/REPLICAS.md): one database, two stateless
# `mupqbaf serve` replicas, and HAProxy in front, which sends requests only to replicas whose
# GET /readyz answers 200 (the database is reachable and accepting writes).
#
#   docker compose up -d --build
#   curl -s localhost:8080/readyz
#
# Replace the password (and give the replicas API keys, docs/OPERATIONS.md "API keys") before real use.
services:
  postgres:
    image: postgres:16
    environment:
      POSTGRES_USER: mupqbaf
      POSTGRES_PASSWORD: change-me
      POSTGRES_DB: mupqbaf
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "mupqbaf", "-d", "mupqbaf"]
      interval: 5s
      timeout: 3s
      retries: 10

  replica-a: &replica
    build: .
    environment:
      MUPQBAF_DATABASE: postgres://mupqbaf:change-me@postgres:5432/mupqbaf
      MUPQBAF_DATABASE_TLS: disable   # the compose network is private; use verify-full beyond it
      MUPQBAF_DATABASE_POOL: "8"
    depends_on:
      postgres:
        condition: service_healthy
    # The image's HEALTHCHECK (mupqbaf healthcheck: liveness) applies; HAProxy checks readiness.
    restart: unless-stopped

  replica-b:
    <<: *replica

  balancer:
    image: haproxy:2.9
    volumes:
      - ./deploy/haproxy.cfg:/usr/local/etc/haproxy/haproxy.cfg:ro
    ports:
      - "8080:8080"
    depends_on:
      - replica-a
      - replica-b
    restart: unless-stopped

volumes:
  pgdata:
