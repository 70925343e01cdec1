# HAProxy 2.6 in front of the replicas (haproxy.cfg from the ConfigMap
# ulysse-proxy-config); robots and operators connect to its Service.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ulysse-proxy
  labels: {app: ulysse-proxy}
spec:
  replicas: 2
  selector:
    matchLabels: {app: ulysse-proxy}
  template:
    metadata:
      labels: {app: ulysse-proxy}
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 99
      containers:
        - name: haproxy
          image: haproxy:2.6-bookworm
          ports:
            - {name: grpc, containerPort: 50051}
            - {name: stats, containerPort: 8404}
          readinessProbe:
            httpGet: {path: /stats, port: stats}
            periodSeconds: 5
          livenessProbe:
            tcpSocket: {port: grpc}
            periodSeconds: 10
          resources:
            requests: {cpu: 250m, memory: 64Mi}
          volumeMounts:
            - {name: config, mountPath: /usr/local/etc/haproxy, readOnly: true}
      volumes:
        - name: config
          configMap: {name: ulysse-proxy-config}
---
apiVersion: v1
kind: Service
metadata:
  name: ulysse
spec:
  type: LoadBalancer
  selector: {app: ulysse-proxy}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: ulysse-proxy
spec:
  maxUnavailable: 1
  selector:
    matchLabels: {app: ulysse-proxy}
