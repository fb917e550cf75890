# The merge of the shards docs/batch/sweep-indexed-job.yaml wrote: the
# report of the unsharded sweep in the pod's log
# (kubectl logs job/hydrac-sweep-merge), exit 3 when a run diverged, 2 when
# the shard set is incomplete or mixed.
apiVersion: batch/v1
kind: Job
metadata:
  name: hydrac-sweep-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: hydrac:0.1.0
          command: [hydrac, sweep, merge, /results]
          volumeMounts:
            - { name: results, mountPath: /results, readOnly: true }
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: hydrac-sweep-results
