# Clients' address: railstab.<namespace>.svc:50051 (gRPC, plaintext here;
# terminate TLS in front or give the server --tls-cert/--tls-key, see
# docs/deploy.md). A job lives in the store of the pod that took it, so with
# more than one replica a client must keep talking to the same pod: use the
# headless Service's per-pod names (railstab-0.railstab-headless) for that.
apiVersion: v1
kind: Service
metadata:
  name: railstab
  labels:
    app.kubernetes.io/name: railstab
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: railstab
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
---
# Headless: a stable DNS name per pod of the StatefulSet
# (railstab-0.railstab-headless.<namespace>.svc), the StatefulSet's
# serviceName; workers and clients that follow one job address its pod.
apiVersion: v1
kind: Service
metadata:
  name: railstab-headless
  labels:
    app.kubernetes.io/name: railstab
spec:
  clusterIP: None
  publishNotReadyAddresses: false
  selector:
    app.kubernetes.io/name: railstab
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
