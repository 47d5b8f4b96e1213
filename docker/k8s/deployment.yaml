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
      terminationGracePeriodSeconds: 20   # > shutdown_grace_ms (15 s)
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      containers:
        - name: rrtformer
          image: rrtformer:latest
          args: ["serve"]
          ports:
            - {name: http, containerPort: 8080}
          env:
            - {name: RRTFORMER_ADDR, value: "0.0.0.0:8080"}
            - {name: RRTFORMER_LOG_FORMAT, value: "json"}
            - {name: RRTFORMER_WORKERS, value: "2"}        # match the CPU limit
            - {name: RRTFORMER_QUEUE_CAPACITY, value: "32"}
            # - name: RRTFORMER_API_KEYS
            #   valueFrom: {secretKeyRef: {name: rrtformer-api-keys, key: keys}}
          resources:
            requests: {cpu: "2", memory: "512Mi"}
            limits: {cpu: "2", memory: "2Gi"}
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 5
            periodSeconds: 10
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
