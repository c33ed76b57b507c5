# Two topologies, checked by reading (no Docker engine runs on the project machines; the same
# shared topology is started by tests/integration/replicas_test.sh for the tests).
#
#   docker compose -f docker/compose.yaml --profile single up --build
#       one server: SQLite + artifact files in the xrl-data volume (the default).
#   docker compose -f docker/compose.yaml --profile shared up --build
#       PostgreSQL 15 and three stateless replicas sharing it: jobs, the queue and artifacts live
#       in the database (volume pg-data); any replica serves any job; a replica that dies has its
#       running job taken over by another after its lease (30 s) lapses.
#
# The database password is a Docker secret (file secrets/pg-password, mode 600, not committed):
# each replica reads it with --store-password-file, so it is never on a command line or in a log.
services:
  xrld:
    profiles: [single]
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:50051:50051"
    volumes:
      - xrl-data:/var/lib/xrl

  postgres:
    profiles: [shared]
    image: postgres:15
    environment:
      POSTGRES_USER: xrl
      POSTGRES_DB: xrl
      POSTGRES_PASSWORD_FILE: /run/secrets/pg-password
    secrets: [pg-password]
    volumes:
      - pg-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "xrl", "-d", "xrl"]
      interval: 2s
      retries: 30

  replica-1: &replica
    profiles: [shared]
    build:
      context: ..
      dockerfile: docker/Dockerfile
    depends_on:
      postgres:
        condition: service_healthy
    secrets: [pg-password]
    # The image's entrypoint is xrld --listen 0.0.0.0:50051 --data-dir /var/lib/xrl; the data dir
    # holds only report scratch space here.
    command: ["--store", "postgresql://xrl@postgres:5432/xrl",
              "--store-password-file", "/run/secrets/pg-password", "--workers", "2"]
    ports:
      - "127.0.0.1:50051:50051"
  replica-2:
    <<: *replica
    ports:
      - "127.0.0.1:50052:50051"
  replica-3:
    <<: *replica
    ports:
      - "127.0.0.1:50053:50051"

secrets:
  pg-password:
    file: ./secrets/pg-password

volumes:
  xrl-data:
  pg-data:
