# The replicas. Each pod is one ulysse-server with its own --replica-id (the
# pod's name); sessions move between pods through the store's leases.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ulysse-server
  labels: {app: ulysse-server}
spec:
  replicas: 3
  selector:
    matchLabels: {app: ulysse-server}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 1, maxSurge: 1}
  template:
    metadata:
      labels: {app: ulysse-server}
    spec:
      # SIGTERM drains: health NOT_SERVING, streams answer their in-flight
      # frames and end, commits are written, leases released (at most
      # shutdown_grace_s = 10 s); this covers it with room to spare.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      containers:
        - name: ulysse-server
          image: ulysse-server:latest
          args: ["--config", "/etc/ulysse/replica.yaml", "--replica-id", "$(POD_NAME)"]
          env:
            - name: POD_NAME
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
            - name: PGPASSWORD
              valueFrom: {secretKeyRef: {name: ulysse-secrets, key: pg-password}}
          ports:
            - {name: grpc, containerPort: 50051}
            - {name: metrics, containerPort: 9464}
          # gRPC health (grpc.health.v1): NOT_SERVING as soon as it drains,
          # so it leaves the Service and the proxy at once.
          readinessProbe:
            grpc: {port: 50051, service: ulysse.v1.Localizer}
            periodSeconds: 2
            failureThreshold: 1
          livenessProbe:
            grpc: {port: 50051}
            initialDelaySeconds: 10
            periodSeconds: 10
            failureThreshold: 3
          resources:
            requests: {cpu: "1", memory: 512Mi}
            limits: {memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
          volumeMounts:
            - {name: config, mountPath: /etc/ulysse/replica.yaml, subPath: replica.yaml, readOnly: true}
            - {name: secrets, mountPath: /etc/ulysse/secrets, readOnly: true}
      volumes:
        - name: config
          configMap: {name: ulysse-config}
        - name: secrets
          secret:
            secretName: ulysse-secrets
            items: [{key: tokens.yaml, path: tokens.yaml}]
