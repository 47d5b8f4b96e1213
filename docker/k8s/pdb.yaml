# Voluntary disruptions (node drains, cluster upgrades) evict at most one
# replica at a time: with 2 replicas, one keeps serving while the other
# drains. Sessions on an evicted pod are lost either way (see README.md,
# "Sessions behind several replicas").
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: rrtformer
  labels: {app: rrtformer}
spec:
  minAvailable: 1
  selector:
    matchLabels: {app: rrtformer}
