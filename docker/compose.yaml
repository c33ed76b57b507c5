# docker compose -f docker/compose.yaml up --build
services:
  xrld:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:50051:50051"
    volumes:
      - xrl-data:/var/lib/xrl
volumes:
  xrl-data:
