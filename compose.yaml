# pathlab on PostgreSQL: one API process, N worker processes, one database.
#   docker compose up --scale worker=4
# Every pathlab process is the image of ./Dockerfile; only the command differs.
# (Docker cannot run on the build machines; tests/it/docker_context.rs checks that
# this file and the Dockerfile agree on the image's commands and ports.)
services:
  db:
    image: postgres:15-bookworm
    environment:
      POSTGRES_USER: pathlab
      POSTGRES_PASSWORD: pathlab
      POSTGRES_DB: pathlab
    volumes:
      - pathlab-pg:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "pathlab", "-d", "pathlab"]
      interval: 5s
      timeout: 3s
      retries: 10

  api:
    build: .
    image: pathlab
    # API only: the workers are the worker service.
    command: ["serve", "--http", "0.0.0.0:8080", "--grpc", "0.0.0.0:50051", "--workers", "0"]
    environment:
      PATHLAB_DB: postgres://pathlab:pathlab@db:5432/pathlab
    ports:
      - "8080:8080"
      - "50051:50051"
    depends_on:
      db:
        condition: service_healthy

  worker:
    image: pathlab
    # One worker task per core of its container; health and metrics on 9090.
    command: ["worker", "--metrics", "0.0.0.0:9090"]
    environment:
      PATHLAB_DB: postgres://pathlab:pathlab@db:5432/pathlab
    healthcheck:
      test: ["CMD", "pathlab", "health", "--url", "http://127.0.0.1:9090"]
      interval: 30s
      timeout: 5s
    depends_on:
      db:
        condition: service_healthy
      api:
        condition: service_started

volumes:
  pathlab-pg:
