# A grail sweep as a Kubernetes Indexed Job: each of the Job's completions
# runs its own shard of the (selector, seed) pairs (JOB_COMPLETION_INDEX,
# 0-based, out of `--shard auto/N`, which must equal `completions`) into its
# own folder on a shared volume; `grail report` merges them afterwards:
#
#   kubectl apply -f deploy/k8s/sweep-job.yaml
#   kubectl wait --for=condition=complete job/grail-sweep --timeout=4h
#   # then, on any pod or machine that mounts the volume:
#   grail report /sweeps/interdependent/shard-* --out /sweeps/interdependent/report
#
# The image is any with `grail` on its PATH (deploy/k8s/Dockerfile builds
# one). The volume claim `grail-sweeps` must be ReadWriteMany (NFS, CephFS, a
# cloud file share): shards write different folders, never the same file. A
# pod that is retried goes on from what its folder holds.
apiVersion: batch/v1
kind: Job
metadata:
  name: grail-sweep
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: grail
          image: grail:latest
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
          command:
            - sh
            - -c
            - grail sweep --scenario interdependent --selectors random,grail,c-grail,m-grail --seeds 1..20 --jobs 2 --shard auto/4 --out /sweeps/interdependent/shard-$JOB_COMPLETION_INDEX
          volumeMounts:
            - name: sweeps
              mountPath: /sweeps
      volumes:
        - name: sweeps
          persistentVolumeClaim:
            claimName: grail-sweeps
