# A node drain takes one replica at a time; its robots move to the others.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: ulysse-server
spec:
  maxUnavailable: 1
  selector:
    matchLabels: {app: ulysse-server}
