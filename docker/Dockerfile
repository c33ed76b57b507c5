# xrld in a container: builds from the repository root (docker build -f docker/Dockerfile .).
# Portable build (no -march=native): the image may run on another CPU than the one that built it.
# No Docker engine runs on the project machines: tests/image/image_test.sh checks the runtime stage
# by building its root file system with mmdebstrap and running xrld there under chroot.
FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN bash scripts/bootstrap.sh && bash scripts/build.sh build -DCMAKE_BUILD_TYPE=Release \
      -DXRL_BUILD_TESTS=OFF -DXRL_BUILD_BENCH=OFF -DXRL_NATIVE=OFF

FROM debian:12
# The runtime packages live in one list, which tests/image/image_test.sh installs into a Debian 12
# root file system (mmdebstrap) and runs xrld, xrlctl and the dashboard in.
COPY docker/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update && grep -v '^[[:space:]]*#' /tmp/runtime-packages.txt | grep -v '^[[:space:]]*$' | \
      xargs apt-get install -y --no-install-recommends && rm -rf /var/lib/apt/lists/* \
      /tmp/runtime-packages.txt
COPY --from=build /src/build/bin/xrld /src/build/bin/xrlctl /usr/local/bin/
VOLUME /var/lib/xrl
EXPOSE 50051
ENTRYPOINT ["xrld", "--listen", "0.0.0.0:50051", "--data-dir", "/var/lib/xrl"]
