# The whole stack, one container per service, all from one image (Dockerfile).
#   docker compose up --build        then open http://localhost:7000/static/ (viewer)
#                                    and http://localhost:8000/docs (trainer)
# Configuration is through ATTRACTOR_* environment variables only: each is the flag of the
# same name (ATTRACTOR_ZENOH_CONNECT is --zenoh-connect). tests/launch/test_compose.py
# checks that every command and variable named here exists in the CLI.
# The services meet through the Zenoh router as clients; on several hosts, point
# ATTRACTOR_ZENOH_CONNECT at the router's address instead (docs/architecture.md, "Containers and several hosts").

x-attractor: &attractor
  image: attractor:latest
  build: .
  restart: "no"
  depends_on:
    zenoh:
      condition: service_started
  environment: &bus
    ATTRACTOR_ZENOH_CONNECT: tcp/zenoh:7447
    ATTRACTOR_ZENOH_MODE: client
    ATTRACTOR_HUB_FALLBACK: "0"
    ATTRACTOR_LOG_LEVEL: INFO
  healthcheck: &alive
    test: ["CMD", "attractor", "alive", "--here", "--log-level", "ERROR"]
    interval: 10s
    timeout: 5s
    retries: 3
    start_period: 30s

services:
  zenoh:
    image: eclipse/zenoh:1.10.2  # the version of the eclipse-zenoh Python package
    command: ["--listen", "tcp/0.0.0.0:7447", "--no-multicast-scouting"]
    ports:
      - "7447:7447"

  trainer:
    <<: *attractor
    command: ["trainer"]
    environment:
      <<: *bus
      ATTRACTOR_HOST: 0.0.0.0
      ATTRACTOR_PORT: "8000"
      ATTRACTOR_DATA_DIR: /data/trainer
      ATTRACTOR_EXECUTOR: process
    volumes:
      - trainer-data:/data/trainer
    ports:
      - "8000:8000"
    healthcheck:
      test: ["CMD", "python", "-c",
             "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/readyz')"]
      interval: 10s
      timeout: 5s
      retries: 3
      start_period: 30s

  simulator:
    <<: *attractor
    command: ["simulator"]
    environment:
      <<: *bus
      ATTRACTOR_ROBOT: katana
      ATTRACTOR_TASK: katana_brick
    healthcheck:
      <<: *alive
      test: ["CMD", "attractor", "alive", "--here", "simulator", "--log-level", "ERROR"]

  tracker:
    <<: *attractor
    command: ["tracker"]
    environment:
      <<: *bus
      ATTRACTOR_SCENARIO: shifts
      ATTRACTOR_TARGET: target
    healthcheck:
      <<: *alive
      test: ["CMD", "attractor", "alive", "--here", "tracker", "--log-level", "ERROR"]

  controller:
    <<: *attractor
    command: ["controller"]
    environment:
      <<: *bus
      ATTRACTOR_ROBOT: katana
      ATTRACTOR_MODEL: katana_brick@production  # the task name: `attractor demo` trains it
      ATTRACTOR_WAIT_FOR_MODEL: "1"  # until it is trained, hold the arm
      ATTRACTOR_TARGET: target
    depends_on:
      trainer:
        condition: service_healthy
      simulator:
        condition: service_healthy
    healthcheck:
      <<: *alive
      test: ["CMD", "attractor", "alive", "--here", "controller", "--log-level", "ERROR"]

  recorder:
    <<: *attractor
    command: ["recorder"]
    environment:
      <<: *bus
      ATTRACTOR_OUT: /recordings/attractor.mcap
    volumes:
      - recordings:/recordings
    healthcheck:
      <<: *alive
      test: ["CMD", "attractor", "alive", "--here", "recorder", "--log-level", "ERROR"]

  viewer:
    <<: *attractor
    command: ["viewer"]
    environment:
      <<: *bus
      ATTRACTOR_HOST: 0.0.0.0
    ports:
      - "7000:7000"
    healthcheck:
      <<: *alive
      test: ["CMD", "attractor", "alive", "--here", "viewer", "--log-level", "ERROR"]

volumes:
  trainer-data:
  recordings:
