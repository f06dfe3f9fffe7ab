# One sweep as a Kubernetes Indexed Job: pod K of N runs shard K/N into a shared volume;
# afterwards run `ringsim merge /out/shard_* --out /out/merged` (e.g. a second Job).
# Failed pods are retried (backoffLimit) and resume from their shard's frames.csv.
apiVersion: batch/v1
kind: Job
metadata:
  name: ringsim-sec5-2
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 32
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: sweep
          image: ringsim:latest          # an image with build/ringsim and configs/
          workingDir: /ringsim
          command: ["/bin/sh", "-c"]
          args:
            - >-
              build/ringsim sweep --config configs/experiments/sec5_2_distance.yaml
              --out /out/shard_${JOB_COMPLETION_INDEX} --shard ${JOB_COMPLETION_INDEX}/16
              --threads 4 --progress lines
          resources:
            requests: {cpu: "4", memory: 2Gi}
          volumeMounts:
            - {name: out, mountPath: /out}
      volumes:
        - name: out
          persistentVolumeClaim: {claimName: ringsim-out}
