# The containerized integration test: hvd on the built-in default scene, two
# hvsim subscribed to its models, an hvctl explore; `check` passes when the
# explore and both simulators succeeded. From the parent of the checkout:
#   docker build -f main/docker/Dockerfile -t haptic-vision .
#   docker compose -f main/docker/compose.yaml up --exit-code-from check
# Discovery is Cyclone's default (multicast on the compose network). The same
# scenario runs without containers in ctest (docker/scenario.sh).
name: haptic-vision
x-node: &node
  image: haptic-vision
  environment:
    HV_DOMAIN: "0"
services:
  hvd:
    <<: *node
    command: ["hvd", "--domain", "0", "--store", "/data/models.sqlite", "--log-format", "json"]
    volumes: ["models:/data"]
    stop_signal: SIGTERM
  sim1:
    <<: *node
    command: ["hvsim", "--domain", "0", "--wait", "300", "--duration", "3", "--realtime"]
  sim2:
    <<: *node
    command: ["hvsim", "--domain", "0", "--wait", "300", "--duration", "3", "--realtime"]
  explore:
    <<: *node
    depends_on: [hvd]
    command: ["sh", "-c", "hvctl --domain 0 status --wait 60 && hvctl --domain 0 explore && hvctl --domain 0 model list"]
  check:
    <<: *node
    depends_on:
      explore: {condition: service_completed_successfully}
      sim1: {condition: service_completed_successfully}
      sim2: {condition: service_completed_successfully}
    command: ["hvctl", "--domain", "0", "model", "list"]
volumes:
  models: {}
