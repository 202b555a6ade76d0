FROM python:3.11-slim
RUN apt-get update && apt-get install -y --no-install-recommends build-essential && rm -rf /var/lib/apt/lists/*
WORKDIR /app
COPY pyproject.toml setup.py README.md alembic.ini ./
COPY backend backend
COPY frontend frontend
COPY migrations migrations
RUN pip install --no-cache-dir -e .
ENV MATCHLAB_DATA_DIR=/data
EXPOSE 8000 8080
CMD ["matchlab", "serve", "--host", "0.0.0.0"]
