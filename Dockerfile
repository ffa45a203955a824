# One image for every service: the locked dependencies and the attractor CLI.
# `docker compose up --build` (compose.yaml) runs one container per service from it.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 PIP_NO_CACHE_DIR=1
WORKDIR /app

# The locked dependencies first: this layer is rebuilt only when the lock changes.
COPY requirements.lock .
RUN pip install -r requirements.lock

COPY pyproject.toml README.md ./
COPY shared shared
COPY services services
COPY examples examples
RUN pip install --no-deps --no-build-isolation . \
    && useradd --create-home attractor \
    && mkdir -p /data/trainer /recordings \
    && chown attractor /data/trainer /recordings
USER attractor

ENTRYPOINT ["attractor"]
CMD ["--help"]
