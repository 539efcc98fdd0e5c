# railstab: build + test, then a slim runtime with railstab-server, the
# railstab CLI and railstab-actuator-emulator (spawned for EMULATOR rigs),
# running as a non-root user with its data on a volume.
#
#   docker build -t railstab .
#   docker run -p 127.0.0.1:50051:50051 -v railstab-data:/data railstab
# (the server listens on 0.0.0.0 inside the container; publish the port on
# 127.0.0.1 of the host unless you set --token-file and TLS.)
#
# With podman/buildah build with --format docker: the OCI image format has
# no HEALTHCHECK and buildah drops it. scripts/container-test.sh builds and
# runs this file on a Debian 12 base made with debootstrap (BASE_IMAGE,
# RUNTIME_IMAGE); docs/deploy.md has the figures.

ARG BASE_IMAGE=debian:12
ARG RUNTIME_IMAGE=debian:12-slim

FROM ${BASE_IMAGE} AS build
ENV DEBIAN_FRONTEND=noninteractive
# The dashboard's browser test needs Node.js >= 20 and npm packages, which a
# Debian 12 image has not: it would skip, so chromium is not installed.
ENV RAILSTAB_DEPS_NO_BROWSER=1
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN apt-get update -q && bash scripts/install-deps.sh \
 && apt-get clean && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DRAILSTAB_BUILD_BENCH=OFF \
 && cmake --build /build -j"$(nproc)"

# The HIL session tests (HilSessionTest.*) pace a 1 kHz loop against the
# wall clock with rules on late wakes and overruns; an image build shares
# the machine with everything else and has no real-time scheduling, so they
# are left to `ctest -L integration` on a quiet host (docs/hil.md).
FROM build AS test
RUN ctest --test-dir /build --output-on-failure -L unit \
 && ctest --test-dir /build --output-on-failure -L integration -E '^HilSessionTest\.'

# Built on the test stage, so an image exists only if the tests pass.
# Collect the binaries and the names of the Debian packages owning exactly
# the shared libraries they load: the runtime stage installs those packages
# from the archive (so Debian's security updates of libssl3 and the others
# apply to the image as to any Debian system) and needs no -dev packages.
FROM test AS bundle
RUN mkdir -p /out/bin \
 && cp /build/server/railstab-server /build/client/railstab \
       /build/emulator/railstab-actuator-emulator /out/bin/ \
 && strip /out/bin/* \
 && for b in /out/bin/*; do ldd "$b" | awk '/=> \// {print $3}'; done | sort -u > /tmp/libs \
 && : > /tmp/packages \
 && while read -r lib; do \
      real="$(readlink -f "$lib")"; owner=""; \
      for cand in "$lib" "$real" "/usr$lib" "/usr$real" "${lib#/usr}" "${real#/usr}"; do \
        owner="$(dpkg-query -S "$cand" 2>/dev/null | head -n1 | cut -d: -f1)" && [ -n "$owner" ] && break; \
      done; \
      if [ -z "$owner" ]; then echo "no Debian package owns $lib" >&2; exit 1; fi; \
      echo "$owner" >> /tmp/packages; \
    done < /tmp/libs \
 && sort -u /tmp/packages > /out/runtime-packages.txt && cat /out/runtime-packages.txt \
 && mkdir -p /out/web && cp -r /build/server/web/. /out/web/

FROM ${RUNTIME_IMAGE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=bundle /out/runtime-packages.txt /usr/share/railstab/runtime-packages.txt
RUN apt-get update -q \
 && xargs -a /usr/share/railstab/runtime-packages.txt \
      apt-get install -y -q --no-install-recommends ca-certificates \
 && apt-get clean && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --user-group --home-dir /data --shell /usr/sbin/nologin railstab \
 && mkdir -p /data && chown railstab:railstab /data
COPY --from=bundle /out/bin/ /usr/local/bin/
# The dashboard's page (--http), found next to the server binary.
COPY --from=bundle /out/web/ /usr/local/bin/web/
RUN railstab --help >/dev/null && railstab-server --help >/dev/null \
 && railstab-actuator-emulator --help >/dev/null
COPY examples/ /usr/share/railstab/examples/
USER railstab
# Writable for the non-root user: `railstab run` and `fetch` write their
# result folders below the working directory.
WORKDIR /data
VOLUME /data
EXPOSE 50051
# Plain-text gRPC to the local port by default. For a TLS-only server set
# RAILSTAB_HEALTH_ARGS, e.g. "--ca-cert /run/secrets/ca.pem" and
# RAILSTAB_HEALTH_SERVER to a name the certificate covers (localhost:50051).
# The health service needs no token.
ENV RAILSTAB_HEALTH_SERVER=127.0.0.1:50051 RAILSTAB_HEALTH_ARGS=""
HEALTHCHECK --interval=10s --timeout=5s --start-period=5s --retries=3 \
  CMD railstab health --server "$RAILSTAB_HEALTH_SERVER" --timeout 3 $RAILSTAB_HEALTH_ARGS
ENTRYPOINT ["railstab-server", "--data", "/data"]
CMD ["--listen", "0.0.0.0:50051", "--grace", "20"]
