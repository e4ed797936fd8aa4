# An image with `grail` on its PATH, for deploy/k8s/sweep-job.yaml:
#   docker build -f deploy/k8s/Dockerfile -t grail:latest .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo install --locked --path . --root /out --bin grail

FROM debian:bookworm-slim
COPY --from=build /out/bin/grail /usr/local/bin/grail
COPY assets /usr/local/share/grail/assets
WORKDIR /usr/local/share/grail
ENTRYPOINT []
