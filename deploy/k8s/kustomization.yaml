# Everything of ulysse on Kubernetes (PostgreSQL is expected outside: a
# managed instance or your own operator; set its address in replica.yaml).
#   kubectl kustomize deploy/k8s            # render
#   kubectl apply -k deploy/k8s             # deploy (after creating the Secret)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: ulysse
resources:
  - namespace.yaml
  - deployment.yaml
  - service.yaml
  - pdb.yaml
  - hpa.yaml
  - proxy.yaml
configMapGenerator:
  - name: ulysse-config
    files:
      - replica.yaml
  - name: ulysse-proxy-config
    files:
      - haproxy.cfg
