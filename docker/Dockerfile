# The same environment as a fresh machine: Debian bookworm + scripts/bootstrap.
# Build from the parent of the checkout so that ../shared comes along:
#   docker build -f main/docker/Dockerfile -t haptic-vision .
FROM debian:bookworm
COPY shared /work/shared
COPY main /work/main
WORKDIR /work/main
RUN scripts/bootstrap && cmake --preset release && cmake --build --preset release
ENV PATH=/work/main/build-release/bin:$PATH
CMD ["hvctl", "--help"]
