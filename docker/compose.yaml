# docker compose -f docker/compose.yaml up --build
services:
  gmdemd:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:8080:8080"   # loopback only on the host, as gmdemd's own default
    volumes:
      - gmdem-data:/var/lib/gmdem
    restart: unless-stopped
volumes:
  gmdem-data:
