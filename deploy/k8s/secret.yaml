# The bearer token every JobService call must carry (--token-file). Replace
# the value before applying, e.g.
#   kubectl create secret generic railstab-token --from-literal=token="$(openssl rand -hex 32)"
# The server reads it once at start: restart the pod after rotating it.
apiVersion: v1
kind: Secret
metadata:
  name: railstab-token
  labels:
    app.kubernetes.io/name: railstab
type: Opaque
stringData:
  token: replace-me-with-a-long-random-token
