# railstab: build + test, then a slim runtime with railstab-server, the
# railstab CLI and railstab-actuator-emulator (spawned for EMULATOR rigs),
# running as a non-root user with its data on a volume.
#
#   docker build -t railstab .
#   docker run -p 50051:50051 -v railstab-data:/data railstab
# (the server listens on 0.0.0.0 inside the container; publish the port on
# 127.0.0.1 of the host unless you set --token-file and TLS.)

FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN apt-get update -q && bash scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DRAILSTAB_BUILD_BENCH=OFF \
 && cmake --build /build -j"$(nproc)"

FROM build AS test
RUN ctest --test-dir /build --output-on-failure -L unit \
 && ctest --test-dir /build --output-on-failure -L integration

# Built on the test stage, so an image exists only if the tests pass.
# Collect the binaries and exactly the shared libraries they load, so the
# runtime stage needs no -dev packages and no package-name guessing.
FROM test AS bundle
RUN mkdir -p /out/bin /out/lib \
 && cp /build/server/railstab-server /build/client/railstab \
       /build/emulator/railstab-actuator-emulator /out/bin/ \
 && strip /out/bin/* \
 && for b in /out/bin/*; do ldd "$b" | awk '/=> \// {print $3}'; done | sort -u \
    | grep -v -E '/(libc|libm|libpthread|libdl|librt|ld-linux[^/]*)\.so' \
    | xargs -I{} cp -L {} /out/lib/ \
 && mkdir -p /out/web && cp -r /build/server/web/. /out/web/

FROM debian:12-slim AS runtime
RUN apt-get update -q && apt-get install -y -q --no-install-recommends ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /data --shell /usr/sbin/nologin railstab \
 && mkdir -p /data && chown railstab:railstab /data
COPY --from=bundle /out/lib/ /usr/local/lib/railstab/
COPY --from=bundle /out/bin/ /usr/local/bin/
# The dashboard's page (--http), found next to the server binary.
COPY --from=bundle /out/web/ /usr/local/bin/web/
RUN echo /usr/local/lib/railstab > /etc/ld.so.conf.d/railstab.conf && ldconfig \
 && railstab --help >/dev/null && railstab-server --help >/dev/null \
 && railstab-actuator-emulator --help >/dev/null
COPY examples/ /usr/share/railstab/examples/
USER railstab
VOLUME /data
EXPOSE 50051
HEALTHCHECK --interval=10s --timeout=5s --start-period=5s --retries=3 \
  CMD ["railstab", "health", "--server", "127.0.0.1:50051", "--timeout", "3"]
ENTRYPOINT ["railstab-server", "--data", "/data"]
CMD ["--listen", "0.0.0.0:50051", "--grace", "20"]
