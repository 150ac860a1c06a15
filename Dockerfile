# demoshape: the study server (API, dashboard, questionnaire) and its 3D page, CPU only.
#   docker build -t demoshape .
#   docker run -p 8000:8000 -v demoshape-data:/data demoshape
# docker-compose.yml runs it with a named volume, or on PostgreSQL (README, "Deployment").

# Stage 1: the pages (Vite + TypeScript) -> /frontend/dist
FROM node:20-bookworm-slim AS frontend
WORKDIR /frontend
COPY frontend/package.json frontend/package-lock.json ./
RUN npm ci --no-audit --no-fund --loglevel=error
COPY frontend/ ./
RUN npm run build

# Stage 2: the wheel -> /wheels; setup.py copies migrations/ and the built pages into it.
FROM python:3.11-slim-bookworm AS wheel
ENV PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1
WORKDIR /src
COPY pyproject.toml setup.py MANIFEST.in README.md ./
COPY backend/ backend/
COPY migrations/ migrations/
COPY --from=frontend /frontend/dist/ frontend/dist/
RUN pip wheel --no-cache-dir --no-deps --wheel-dir /wheels .

# Stage 3: the server on a slim Python with the CPU build of torch
FROM python:3.11-slim-bookworm
ENV PYTHONUNBUFFERED=1 \
    PYTHONDONTWRITEBYTECODE=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

# pg_dump and pg_restore for `demoshape backup` / `restore` on PostgreSQL (the compose file's 15).
# hadolint ignore=DL3008
RUN apt-get update \
    && apt-get install -y --no-install-recommends postgresql-client-15 \
    && rm -rf /var/lib/apt/lists/*

# torch first, from the CPU index, so that nothing pulls a CUDA build (pyproject pins 2.13.0).
RUN pip install --no-cache-dir torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu

# The other dependencies, listed from pyproject.toml: this layer survives source edits.
COPY pyproject.toml /tmp/pyproject.toml
RUN python -c "import tomllib; print('\n'.join(tomllib.load(open('/tmp/pyproject.toml', 'rb'))['project']['dependencies']))" > /tmp/requirements.txt \
    && pip install --no-cache-dir -r /tmp/requirements.txt \
    && rm /tmp/requirements.txt /tmp/pyproject.toml

# The project from its wheel, which carries the migrations and the pages (no source tree here).
COPY --from=wheel /wheels/ /tmp/wheels/
RUN pip install --no-cache-dir /tmp/wheels/demoshape-*.whl \
    && rm -rf /tmp/wheels

# An unprivileged user owns /data: the SQLite database, the policy cache, backups.
RUN useradd --create-home --uid 10001 --user-group demoshape \
    && mkdir -p /data \
    && chown demoshape:demoshape /data
ENV DATABASE_URL=sqlite:////data/demoshape.db \
    DEMOSHAPE_DATA_DIR=/data
USER 10001:10001
WORKDIR /data

# 8000: API, dashboard, questionnaire and the 3D page (/viz/; its process is on loopback).
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=60s --retries=3 \
    CMD ["python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4)"]
CMD ["demoshape", "serve", "--host", "0.0.0.0", "--port", "8000"]
