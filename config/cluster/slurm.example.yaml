# dask-jobqueue SLURMCluster options for `uw-dataset render OUT --slurm config/cluster/slurm.example.yaml`.
# Every key except `workers` goes to dask_jobqueue.SLURMCluster(**options); `workers` is the
# number of Dask workers (= SLURM jobs here, one GPU each) the cluster scales to.
# OUT (the dataset folder) must be on a file system all nodes share.
workers: 8
queue: gpu                    # SLURM partition
account: my_project
cores: 4                      # CPU cores per job (Blender's scene sync uses them)
processes: 1                  # one Dask worker per job: one render process per GPU
memory: 32GB
walltime: '12:00:00'
job_extra_directives:
  - '--gres=gpu:1'            # one GPU per worker (V100/P100/A100, as on IDUN)
job_script_prologue:
  - 'module load Python/3.11'
  - 'source /path/to/venv/bin/activate'
local_directory: $TMPDIR
log_directory: slurm-logs
