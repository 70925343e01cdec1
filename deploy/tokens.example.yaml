# Bearer tokens of ulysse-server (--tokens-file). Replace every token with a
# random string of at least 16 characters (e.g. `openssl rand -hex 24`).
tokens:
  - name: robot-7
    token: "replace-me-robot-7-token"
    role: robot
    sessions: [robot-7]
  - name: operators
    token: "replace-me-operator-token"
    role: operator
  - name: admin
    token: "replace-me-admin-token-x"
    role: admin
