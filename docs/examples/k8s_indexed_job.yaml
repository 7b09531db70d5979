# A dataset rendered by a Kubernetes indexed job (docs/robotics.md): pod k
# renders shard k+1/16 of the sweep into one shared volume; a restarted pod
# resumes its own shard. python/tests/test_manifests.py validates this file
# against the Kubernetes API schemas (kubernetes-validate, strict).
apiVersion: batch/v1
kind: Job
metadata:
  name: undersea-dataset
spec:
  completions: 16
  parallelism: 16
  completionMode: Indexed
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: render
          image: undersea:latest
          command: ["sh", "-c", "undersea batch /data/sweep.toml --out /data/dataset --shard $((JOB_COMPLETION_INDEX + 1))/16"]
          resources:
            limits:
              nvidia.com/gpu: 1
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: undersea-data
