# Headless: one DNS record per ready replica pod, which the proxy resolves
# into its servers (haproxy.cfg, server-template). Not for robots: they go
# through the proxy's Service (proxy.yaml).
apiVersion: v1
kind: Service
metadata:
  name: ulysse-replicas
spec:
  clusterIP: None
  selector: {app: ulysse-server}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
    - {name: metrics, port: 9464, targetPort: metrics}
