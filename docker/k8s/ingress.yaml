# ingress-nginx in front of several replicas (see docker/README.md,
# "Sessions behind several replicas").
#
# Sessions live in one pod's memory, so every /v1/sessions request of one
# client (create, get, updates, delete, the WebSocket stream) must reach the
# same pod. A create carries no session id yet, so the hash key is a header
# the client sends on every session request, the create included:
# `X-Session-Key` (e.g. the robot's name). Stateless routes stay round-robin.
#
# Not applied to a live cluster here (no Kubernetes or Docker on the
# development machines); YAML syntax checked only.
#
# ingress-nginx keeps load-balancing settings such as upstream-hash-by per
# backend (namespace-service-port), not per Ingress: two Ingresses on one
# Service share one backend and the hash would apply to both or neither
# (kubernetes/ingress-nginx#3891, #12399). Hence a second Service over the
# same pods, used only by the sticky Ingress.
apiVersion: v1
kind: Service
metadata:
  name: rrtformer-sessions
  labels: {app: rrtformer}
spec:
  selector: {app: rrtformer}
  ports:
    - {name: http, port: 80, targetPort: http}
---
# Stateless routes (/v1/plan, /v1/planners, /openapi.json, /docs, ...):
# round-robin over the ready pods.
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: rrtformer
  annotations:
    # The service accepts bodies up to max_body_bytes (64 MiB by default);
    # ingress-nginx would stop them at 1 MiB.
    nginx.ingress.kubernetes.io/proxy-body-size: "64m"
    # Stateless routes to the least loaded pod: ingress-nginx has no
    # least_conn; EWMA (peak latency) is its load-aware balancer. The
    # routing that scripts/scale_out.sh runs for real uses least_conn.
    nginx.ingress.kubernetes.io/load-balance: "ewma"
spec:
  ingressClassName: nginx
  rules:
    - host: rrtformer.example.com   # yours; the same in both Ingresses
      http:
        paths:
          - path: /
            pathType: Prefix
            backend:
              service: {name: rrtformer, port: {name: http}}
---
# Session routes: consistent hashing on X-Session-Key. The longer prefix wins
# over "/" above. ingress-nginx proxies WebSocket upgrades without any
# annotation; the timeouts below bound an idle stream (the service pings
# every 20 s, so a live stream never comes near them).
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: rrtformer-sessions
  annotations:
    nginx.ingress.kubernetes.io/upstream-hash-by: "$http_x_session_key"
    nginx.ingress.kubernetes.io/proxy-read-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-send-timeout: "3600"
    # A create carries the whole map.
    nginx.ingress.kubernetes.io/proxy-body-size: "64m"
spec:
  ingressClassName: nginx
  rules:
    - host: rrtformer.example.com
      http:
        paths:
          - path: /v1/sessions
            pathType: Prefix
            backend:
              service: {name: rrtformer-sessions, port: {name: http}}
