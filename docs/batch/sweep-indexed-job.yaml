# A `hydrac sweep` as a Kubernetes Indexed Job: one shard per completion
# index (JOB_COMPLETION_INDEX, 0-based; the control plane sets it), N given
# as --shard-count and equal to `completions`. The shard files go to a
# volume every pod and the merge see (a ReadWriteMany claim).
#
#   kubectl apply -f docs/batch/sweep-indexed-job.yaml      # the shards
#   kubectl wait --for=condition=complete --timeout=2h job/hydrac-sweep
#   kubectl apply -f docs/batch/sweep-merge-job.yaml         # or see docs/batch.md
#
# The image is yours: one with `hydrac` on its PATH and the spec at /spec
# (here from a ConfigMap: kubectl create configmap hydrac-spec
# --from-file=rig4.yaml=spec/manipulators/rig4.yaml).
apiVersion: batch/v1
kind: Job
metadata:
  name: hydrac-sweep
spec:
  completionMode: Indexed
  completions: 8        # N: must equal --shard-count below
  parallelism: 8
  backoffLimit: 16      # a failed pod is retried; its shard file is written whole or not at all
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: hydrac:0.1.0
          command:
            - hydrac
            - sweep
            - /spec/rig4.yaml
            - --runs
            - "200"
            - --seed
            - "1"
            - --shard-count
            - "8"
            - --out
            - /results
          env:
            - name: RAYON_NUM_THREADS
              value: "2"
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
          volumeMounts:
            - { name: spec, mountPath: /spec, readOnly: true }
            - { name: results, mountPath: /results }
      volumes:
        - name: spec
          configMap:
            name: hydrac-spec
        - name: results
          persistentVolumeClaim:
            claimName: hydrac-sweep-results
