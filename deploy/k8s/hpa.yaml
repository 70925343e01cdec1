# More replicas when the vision workers are busy (a replica of 2 cores
# serves about 32 robots at 10 Hz; bench/README.md). Scaling down drains a
# pod like any SIGTERM: its robots resume elsewhere.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: ulysse-server
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: ulysse-server}
  minReplicas: 3
  maxReplicas: 12
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
      policies: [{type: Pods, value: 1, periodSeconds: 60}]
