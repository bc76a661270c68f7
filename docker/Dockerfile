# gmdemd container: build stage runs the same scripts/install-deps and CMake Release build as `make build`;
# the runtime stage holds only the binaries, the schemas and the shared libraries they need.
# Build from the repository root:  docker build -f docker/Dockerfile -t gmdem .
FROM debian:bookworm-slim AS build
WORKDIR /src
COPY scripts/install-deps scripts/install-deps
RUN scripts/install-deps
COPY . .
RUN cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DGMDEM_BUILD_TESTS=OFF -DGMDEM_BUILD_BENCH=OFF \
 && cmake --build build/release -j"$(nproc)" --target gmdemd gmdem

FROM debian:bookworm-slim AS runtime
COPY scripts/install-deps /tmp/install-deps
RUN /tmp/install-deps --runtime && rm /tmp/install-deps \
 && useradd --system --uid 10001 --home-dir /var/lib/gmdem --shell /usr/sbin/nologin gmdem \
 && mkdir -p /var/lib/gmdem && chown gmdem:gmdem /var/lib/gmdem
COPY --from=build /src/build/release/server/gmdemd /usr/local/bin/gmdemd
COPY --from=build /src/build/release/engine/gmdem /usr/local/bin/gmdem
COPY --from=build /src/schemas /usr/share/gmdem/schemas
ENV GMDEM_SCHEMA_DIR=/usr/share/gmdem/schemas
USER gmdem
EXPOSE 8080
VOLUME ["/var/lib/gmdem"]
HEALTHCHECK --interval=30s --timeout=3s --start-period=10s CMD curl -fsS http://127.0.0.1:8080/v1/health || exit 1
ENTRYPOINT ["gmdemd", "--listen", "0.0.0.0:8080", "--data-dir", "/var/lib/gmdem"]
