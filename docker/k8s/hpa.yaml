# Planning is CPU-bound: scale on CPU. Requests beyond a pod's queue get 503
# OVERLOADED with Retry-After, which clients should honour while new pods start.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: rrtformer
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: rrtformer
  minReplicas: 2
  maxReplicas: 20
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
