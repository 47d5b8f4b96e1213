apiVersion: apps/v1
kind: Deployment
metadata:
  name: rrtformer
  labels: {app: rrtformer}
spec:
  replicas: 2
  selector:
    matchLabels: {app: rrtformer}
  template:
    metadata:
      labels: {app: rrtformer}
    spec:
      # preStop sleep (5 s) + shutdown_grace_ms (15 s) + margin.
      terminationGracePeriodSeconds: 25
      automountServiceAccountToken: false   # the service never calls the API server
      # Pod Security Standards "restricted": non-root, no privilege
      # escalation, no capabilities, RuntimeDefault seccomp.
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: rrtformer
          # Pin a released tag (or a digest): with `latest` Kubernetes
          # defaults to pulling on every start.
          image: rrtformer:0.1.0
          imagePullPolicy: IfNotPresent
          args: ["serve"]
          ports:
            - {name: http, containerPort: 8080}
          env:
            - {name: RRTFORMER_ADDR, value: "0.0.0.0:8080"}
            - {name: RRTFORMER_LOG_FORMAT, value: "json"}
            - {name: RRTFORMER_WORKERS, value: "2"}        # match the CPU limit
            - {name: RRTFORMER_QUEUE_CAPACITY, value: "32"}
            # The memory limit below is derived from these budgets (the
            # arithmetic is in docker/README.md): 256 MiB of bodies in flight
            # (≈ 2× that at peak) + 768 MiB of sessions + 256 MiB of stored
            # maps + the process at rest.
            - {name: RRTFORMER_MAX_BODY_BYTES_IN_FLIGHT, value: "268435456"}
            - {name: RRTFORMER_MAX_SESSION_BYTES, value: "805306368"}
            - {name: RRTFORMER_MAX_MAP_STORE_BYTES, value: "268435456"}
            # - name: RRTFORMER_API_KEYS
            #   valueFrom: {secretKeyRef: {name: rrtformer-api-keys, key: keys}}
          resources:
            requests: {cpu: "2", memory: "1Gi"}
            limits: {cpu: "2", memory: "2Gi"}
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 5
            periodSeconds: 10
          lifecycle:
            # Endpoints are removed asynchronously after the pod is marked
            # terminating; keep serving for a few seconds so the ingress and
            # kube-proxy stop sending new requests before SIGTERM starts
            # the drain. (Debian's /bin/sleep is in the image.)
            preStop:
              exec: {command: ["/bin/sleep", "5"]}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            capabilities: {drop: ["ALL"]}
          volumeMounts:
            # The root file system is read-only; a small scratch /tmp for
            # libraries that expect one (the service itself writes nothing).
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: tmp
          emptyDir: {sizeLimit: 64Mi}
