# ulysse-server image: built from this repository on Debian 12 with the
# project's own scripts, run from a slim Debian 12 with the runtime
# libraries only, as a non-root user. From the repository root:
#   docker build -f deploy/Dockerfile -t ulysse-server .
# The same image runs a replica (the default) or, with --entrypoint ulysse,
# the CLI (health checks, uploads, replay).

FROM debian:12 AS build
WORKDIR /src
COPY . .
# scripts/setup installs the Debian build packages (it is the only place that
# does); the tests and benchmarks are not built into the image.
RUN scripts/setup \
 && ULYSSE_BUILD_DIR=/build scripts/build -DULYSSE_BUILD_TESTS=OFF -DULYSSE_BUILD_BENCH=OFF \
 && install -D -m 0755 /build/server/ulysse-server /out/usr/local/bin/ulysse-server \
 && install -D -m 0755 /build/client/ulysse /out/usr/local/bin/ulysse

FROM debian:12-slim AS runtime
# The shared libraries the two binaries link (ldd), by their Debian 12 packages.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623 libre2-9 libc-ares2 \
      libopencv-core406 libopencv-imgproc406 libopencv-imgcodecs406 libopencv-contrib406 \
      libopencv-calib3d406 libopencv-features2d406 libopencv-flann406 libopencv-video406 libopencv-dnn406 \
      libgoogle-glog0v6 libgflags2.2 libcholmod3 libspqr2 libcxsparse3 libtbb12 libatlas3-base \
      libyaml-cpp0.7 libspdlog1.10 libfmt9 libsqlite3-0 libpq5 libssl3 \
      libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 libisal2 liblodepng0 \
      ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /var/lib/ulysse --create-home ulysse
COPY --from=build /out/ /
USER ulysse
WORKDIR /var/lib/ulysse
EXPOSE 50051 9464
# The gRPC health service, as the proxy and Kubernetes probe it.
HEALTHCHECK --interval=5s --timeout=2s CMD ["ulysse", "health", "--server", "127.0.0.1:50051", "--timeout-s", "1"]
ENTRYPOINT ["ulysse-server"]
CMD ["--config", "/etc/ulysse/replica.yaml"]
