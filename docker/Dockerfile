# xrld in a container: builds from the repository root (docker build -f docker/Dockerfile .).
# Portable build (no -march=native): the image may run on another CPU than the one that built it.
# No Docker engine runs on the project machines, so this file is checked by reading only.
# The runtime image carries gnuplot and Graphviz: pipeline jobs render their report with them.
FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN bash scripts/bootstrap.sh && bash scripts/build.sh build -DCMAKE_BUILD_TYPE=Release \
      -DXRL_BUILD_TESTS=OFF -DXRL_BUILD_BENCH=OFF -DXRL_NATIVE=OFF

FROM debian:12
RUN apt-get update && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libprotobuf32 libspdlog1.10 libsqlite3-0 libpq5 libonnx1 \
      gnuplot-nox graphviz fonts-dejavu-core && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/bin/xrld /src/build/bin/xrlctl /usr/local/bin/
VOLUME /var/lib/xrl
EXPOSE 50051
ENTRYPOINT ["xrld", "--listen", "0.0.0.0:50051", "--data-dir", "/var/lib/xrl"]
