#!/usr/bin/env bash
# Three `rrtformer serve` replicas behind nginx on one machine (loopback only).
#
#   BIN=target/release/rrtformer bash scripts/scale_out.sh start DIR
#   bash scripts/scale_out.sh stop DIR
#
# start: replicas on 127.0.0.1:19091-19093 (2 workers each unless WORKERS
# is set), nginx on 127.0.0.1:19090 with the routing of docker/k8s: requests
# under /v1/sessions are hashed consistently on the client's X-Session-Key
# header (the create included, so a session's every request and its
# WebSocket stream reach the replica that holds it), everything else goes to
# the replica with the fewest active connections. A replica that stops
# answering is skipped (its keys move to the next replica on the ring, where
# their sessions answer 404 until the client creates them again). DIR holds
# the nginx config, the pids and the logs. Needs nginx (Debian: apt-get
# install nginx).
set -euo pipefail
cmd="${1:?usage: scale_out.sh start|stop DIR}"
dir="${2:?usage: scale_out.sh start|stop DIR}"
PORTS=(19091 19092 19093)
FRONT=19090

stop() {
  if [ -f "$dir/nginx.pid" ]; then
    kill -TERM "$(cat "$dir/nginx.pid")" 2>/dev/null || true
  fi
  for f in "$dir"/replica-*.pid; do
    [ -f "$f" ] && kill -TERM "$(cat "$f")" 2>/dev/null || true
  done
  sleep 0.5
}

start() {
  : "${BIN:?set BIN to the rrtformer binary}"
  command -v nginx >/dev/null || { echo "nginx not found (apt-get install nginx)"; exit 1; }
  mkdir -p "$dir"
  for port in "${PORTS[@]}"; do
    RRTFORMER_WORKERS="${WORKERS:-2}" "$BIN" serve --addr "127.0.0.1:$port" \
      >"$dir/replica-$port.log" 2>&1 &
    echo $! >"$dir/replica-$port.pid"
  done
  local servers=""
  for port in "${PORTS[@]}"; do
    servers+="    server 127.0.0.1:$port max_fails=1 fail_timeout=30s;"$'\n'
  done
  cat >"$dir/nginx.conf" <<EOF
worker_processes 1;
pid $dir/nginx.pid;
error_log $dir/nginx-error.log warn;
events { worker_connections 1024; }
http {
  access_log $dir/nginx-access.log;
  client_body_temp_path $dir/body;
  proxy_temp_path $dir/proxy;
  fastcgi_temp_path $dir/fastcgi;
  uwsgi_temp_path $dir/uwsgi;
  scgi_temp_path $dir/scgi;
  client_max_body_size 64m;
  # Sessions: one replica per client key, the same as long as it is up.
  upstream sessions {
    hash \$http_x_session_key consistent;
$servers  }
  # Stateless routes: the replica with the fewest active connections.
  upstream stateless {
    least_conn;
$servers    keepalive 16;
  }
  map \$http_upgrade \$connection_upgrade { default upgrade; '' close; }
  server {
    listen 127.0.0.1:$FRONT;
    proxy_http_version 1.1;
    proxy_set_header Host \$host;
    proxy_next_upstream error timeout;
    location /v1/sessions {
      proxy_pass http://sessions;
      proxy_set_header Upgrade \$http_upgrade;
      proxy_set_header Connection \$connection_upgrade;
      proxy_read_timeout 3600s;
      proxy_send_timeout 3600s;
    }
    location / {
      proxy_pass http://stateless;
      proxy_set_header Connection "";
    }
  }
}
EOF
  for port in "${PORTS[@]}"; do
    for _ in $(seq 1 100); do
      curl -sf "http://127.0.0.1:$port/readyz" >/dev/null && break
      sleep 0.1
    done
    curl -sf "http://127.0.0.1:$port/readyz" >/dev/null || { echo "replica $port did not start"; cat "$dir/replica-$port.log"; stop; exit 1; }
  done
  nginx -c "$dir/nginx.conf" -p "$dir"
  for _ in $(seq 1 50); do
    curl -sf "http://127.0.0.1:$FRONT/readyz" >/dev/null && break
    sleep 0.1
  done
  curl -sf "http://127.0.0.1:$FRONT/readyz" >/dev/null || { echo "nginx did not start"; cat "$dir/nginx-error.log"; stop; exit 1; }
  echo "front http://127.0.0.1:$FRONT, replicas ${PORTS[*]}"
}

case "$cmd" in
  start) start ;;
  stop) stop ;;
  *) echo "usage: scale_out.sh start|stop DIR"; exit 2 ;;
esac
