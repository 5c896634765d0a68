# A Ray cluster of existing machines for `regrasp ... --ray auto` (`ray up docs/cluster/ray-up.yaml`),
# with Ray's "local" node provider: the machines are listed, Ray starts itself on them over ssh.
# Every node gets the same regrasp wheel (built once: see README, "As a package, and on a Ray
# cluster"); nothing else is shared between the nodes: the model, URDFs and data files go through
# Ray's object store, and the parts' results come back to the machine running the command.
#
#   ray up docs/cluster/ray-up.yaml            # start (or update) the cluster
#   ray attach docs/cluster/ray-up.yaml        # a shell on the head node, then e.g.:
#     regrasp collect --objects train --grasps-per-object 2500 --seed 4 --random-regrasp-mm 30 \
#         --out data/train.mcap --ray auto
#     regrasp eval quality --data data/train.mcap --out results/table1 --ray auto
#   ray down docs/cluster/ray-up.yaml
#
# Tested here only as far as `--ray HOST:PORT` against a cluster started by `ray start` (see
# BENCHMARKS.md); adapt the addresses, user, key and paths.
cluster_name: regrasp

provider:
  type: local
  head_ip: 10.0.0.10
  worker_ips: [10.0.0.11, 10.0.0.12, 10.0.0.13]

auth:
  ssh_user: regrasp
  ssh_private_key: ~/.ssh/id_ed25519

# The same Python minor version on every node (the wheel is built for one, e.g. cp311).
file_mounts:
  /home/regrasp/wheels: ./dist   # holds regrasp-0.1.0-cp311-cp311-manylinux_*.whl

setup_commands:
  - python3.11 -m venv ~/regrasp-venv
  - ~/regrasp-venv/bin/pip install --upgrade pip
  - ~/regrasp-venv/bin/pip install "$(ls ~/wheels/regrasp-*.whl | tail -1)[ray]"

head_start_ray_commands:
  - ~/regrasp-venv/bin/ray stop
  - ~/regrasp-venv/bin/ray start --head --port=6379 --autoscaling-config=~/ray_bootstrap_config.yaml

worker_start_ray_commands:
  - ~/regrasp-venv/bin/ray stop
  - ~/regrasp-venv/bin/ray start --address=$RAY_HEAD_IP:6379
