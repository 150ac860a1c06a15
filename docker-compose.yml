# demoshape in containers (README, "Deployment"):
#   docker compose up                       the app on SQLite in the volume demoshape-data:
#                                           dashboard, API and 3D page (/viz/) on :8000
#   docker compose --profile postgres up    PostgreSQL too, and a second app on it (app-postgres):
#                                           dashboard, API and 3D page (/viz/) on :8001
#   docker compose --profile postgres up app-postgres    only PostgreSQL and the app on it
# Secrets come from the environment (or an .env file beside this one): DEMOSHAPE_ADMIN_PASSWORD,
# DEMOSHAPE_API_TOKEN, POSTGRES_PASSWORD. Unset, the admin's password is generated and printed
# once in the app's log. The postgres profile requires POSTGRES_PASSWORD: there is no default,
# and PostgreSQL's image refuses to create its database without one. (A required variable
# would stop the SQLite `docker compose up` too: Compose interpolates the whole file first.)
name: demoshape

x-app: &app
  build: .
  image: demoshape:latest
  restart: unless-stopped
  healthcheck:
    test:
      - CMD
      - python
      - -c
      - import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4)
    interval: 30s
    timeout: 5s
    retries: 3
    start_period: 60s

# Passed through from the host when set there (a name without a value), left unset otherwise.
x-app-environment: &app-environment
  DEMOSHAPE_ADMIN_USERNAME:
  DEMOSHAPE_ADMIN_PASSWORD:
  DEMOSHAPE_API_TOKEN:
  DEMOSHAPE_PUBLIC_URL:
  DEMOSHAPE_DATA_DIR: /data

services:
  app:
    <<: *app
    environment:
      <<: *app-environment
      DATABASE_URL: sqlite:////data/demoshape.db
    # Only the server's port: the 3D page is its /viz/, and the page's process listens on
    # the container's loopback alone.
    ports:
      - "8000:8000"
    volumes:
      - demoshape-data:/data

  app-postgres:
    <<: *app
    profiles: [postgres]
    depends_on:
      postgres:
        condition: service_healthy
    environment:
      <<: *app-environment
      # A password with URL-reserved characters (@ : / % ...) must be percent-encoded here.
      DATABASE_URL: postgresql+psycopg://demoshape:${POSTGRES_PASSWORD:-}@postgres:5432/demoshape
    ports:
      - "8001:8000"
    volumes:
      - app-postgres-data:/data

  postgres:
    image: postgres:15-bookworm
    profiles: [postgres]
    restart: unless-stopped
    environment:
      POSTGRES_USER: demoshape
      POSTGRES_DB: demoshape
      # Empty unless set: the image then refuses to initialise ("You must specify
      # POSTGRES_PASSWORD to a non-empty value"), so the profile never runs with a known one.
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:-}
    volumes:
      - postgres-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U demoshape -d demoshape"]
      interval: 10s
      timeout: 5s
      retries: 5
      start_period: 10s

volumes:
  # The SQLite database, the policy cache and backups of the app on SQLite.
  demoshape-data:
  # The policy cache and backups of the app on PostgreSQL (its data is in postgres-data).
  app-postgres-data:
  postgres-data:
