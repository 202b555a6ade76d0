# matchlab in containers: the API/dashboard, a worker pool and (profile "postgres") PostgreSQL.
#   docker compose up                      # SQLite in the shared volume
#   docker compose --profile postgres up   # the same app on PostgreSQL
# Services bind 127.0.0.1 on the host; set MATCHLAB_TOKEN for delete / robot endpoints.
x-app: &app
  build: .
  image: matchlab:latest
  environment:
    MATCHLAB_DATA_DIR: /data
    MATCHLAB_TOKEN: ${MATCHLAB_TOKEN:-change-me}
    DATABASE_URL: ${DATABASE_URL:-}
  volumes:
    - matchlab-data:/data
    - ${MATCHLAB_LOGS:-../shared/data/rcg}:/logs:ro

services:
  api:
    <<: *app
    command: ["matchlab", "serve", "--host", "0.0.0.0", "--workers", "0", "--import", "/logs"]
    ports:
      - "127.0.0.1:8000:8000"
      - "127.0.0.1:8080:8080"
    environment:
      MATCHLAB_DATA_DIR: /data
      MATCHLAB_TOKEN: ${MATCHLAB_TOKEN:-change-me}
      MATCHLAB_VIEWER_HOST: 0.0.0.0
      DATABASE_URL: ${DATABASE_URL:-}

  worker:
    <<: *app
    command: ["matchlab", "worker"]
    depends_on: [api]

  postgres:
    image: postgres:16
    profiles: ["postgres"]
    environment:
      POSTGRES_USER: matchlab
      POSTGRES_PASSWORD: matchlab
      POSTGRES_DB: matchlab
    volumes:
      - matchlab-pg:/var/lib/postgresql/data
    ports:
      - "127.0.0.1:5432:5432"

volumes:
  matchlab-data:
  matchlab-pg:
