# Not applied by kustomization.yaml: fill in real values and create it first,
#   kubectl -n ulysse create secret generic ulysse-secrets \
#     --from-file=tokens.yaml=my-tokens.yaml --from-literal=pg-password='...'
# or edit this file and `kubectl apply -f` it. Tokens: docs/api.md.
apiVersion: v1
kind: Secret
metadata:
  name: ulysse-secrets
  namespace: ulysse
type: Opaque
stringData:
  pg-password: "replace-me"
  tokens.yaml: |
    tokens:
      - name: robot-7
        token: "replace-me-robot-7-token"
        role: robot
        sessions: [robot-7]
      - name: operators
        token: "replace-me-operator-token"
        role: operator
