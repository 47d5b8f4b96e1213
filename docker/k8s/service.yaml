apiVersion: v1
kind: Service
metadata:
  name: rrtformer
  labels: {app: rrtformer}
spec:
  selector: {app: rrtformer}
  ports:
    - {name: http, port: 80, targetPort: http}
