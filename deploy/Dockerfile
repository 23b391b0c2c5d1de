# A container for the service (or the shore tools: override the command).
#   docker build -f deploy/Dockerfile -t auv-npc .
#   docker run --net=host -v $PWD/deploy/serve.toml:/etc/auv-npc/serve.toml auv-npc
FROM python:3.11-slim
WORKDIR /opt/auv-npc
COPY pyproject.toml README.md LICENSE ./
# every room pyproject.toml maps into the auv_npc namespace (the install refuses a missing one); only the
# vehicle dependencies are installed: no matplotlib or mcap in the container
COPY protocol ./protocol
COPY service ./service
COPY sitl ./sitl
COPY harness ./harness
COPY shore ./shore
COPY cli ./cli
RUN pip install --no-cache-dir .
# numba caches the compiled predictor here (site-packages is read-only for the user below)
ENV NUMBA_CACHE_DIR=/tmp/numba-cache
# No `auv-npc kernels build` baked in: the slim image has no C compiler, and a build is for the CPU it is made
# on, not the one the image runs on. To have the lean service (~50 MB, no numba), run the build in the
# running container with a compiler, into a volume: -e AUV_NPC_KERNELS_DIR=/kernels -v kernels:/kernels
USER nobody
ENTRYPOINT ["auv-npc"]
CMD ["serve", "--config", "/etc/auv-npc/serve.toml"]
