# railstab-server. A StatefulSet, not a Deployment: each server keeps its
# job store (SQLite in WAL mode) and result files under --data, which must
# survive restarts and rescheduling and must never be shared by two
# processes; volumeClaimTemplates give every pod its own persistent volume,
# re-attached to the same pod name (railstab-0, ...) after a restart.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: railstab
  labels:
    app.kubernetes.io/name: railstab
spec:
  serviceName: railstab-headless
  replicas: 1
  podManagementPolicy: Parallel
  selector:
    matchLabels:
      app.kubernetes.io/name: railstab
  template:
    metadata:
      labels:
        app.kubernetes.io/name: railstab
    spec:
      # SIGTERM drains: running jobs get --grace seconds, then are recorded
      # INTERRUPTED; the pod must be given a little longer than that.
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        fsGroupChangePolicy: OnRootMismatch
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: railstab-server
          image: railstab:latest
          imagePullPolicy: IfNotPresent
          command: ["railstab-server"]
          args:
            - --data=/data
            - --listen=0.0.0.0:50051
            - --token-file=/run/secrets/railstab/token
            - --workers=2
            - --grace=20
            - --retain-days=30
            - --max-jobs=1000
            - --log-level=info
            # Optimisation batches go to every ready pod of the headless
            # Service, this one included (docs/deploy.md, "Workers").
            - --fanout=dns:///railstab-headless:50051
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          # grpc.health.v1 needs no token. The kubelet's gRPC probe speaks
          # plaintext only: with --tls-cert use an exec probe instead
          # (railstab health --ca-cert ..., docs/deploy.md).
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 30
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 3
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 20
            timeoutSeconds: 5
            failureThreshold: 3
          resources:
            # --workers 2: one job per core at most.
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /data
            - name: token
              mountPath: /run/secrets/railstab
              readOnly: true
            # SQLite's temporary files; the root filesystem is read-only.
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: token
          secret:
            secretName: railstab-token
            defaultMode: 0400
        - name: tmp
          emptyDir:
            sizeLimit: 256Mi
  volumeClaimTemplates:
    - metadata:
        name: data
        labels:
          app.kubernetes.io/name: railstab
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 10Gi
