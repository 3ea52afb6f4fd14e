# A Ray cluster for clutterbt's episode benchmarks (docs/benchmarks.md, "On a Ray cluster").
#
# Copy it, put your machines' names in `provider`, and run from this checkout (Ray's cluster
# launcher needs `pip install "ray[default]"` on your machine):
#
#   ray up ray-cluster.yaml
#   ray exec ray-cluster.yaml "cd ~/clutterbt && .venv/bin/clutterbt bench find-in-bin --table IV \
#       --episodes 500 --physics fast --executor ray --ray-address auto --json ~/table-iv.json"
#   ray rsync-down ray-cluster.yaml ~/table-iv.json .
#   ray down ray-cluster.yaml
#
# Every node runs the same checkout in the same way as `make venv` (Python 3.11, the CPU build of
# torch, the system libraries libusb-1.0-0 and graphviz, Mesa's EGL for pybullet's renderer), so an
# episode gives the same result on any node: one episode is one Ray task, seeded, in a fresh
# worker process. A node without a working EGL plugin renders with TinyRenderer instead, which
# changes the frames slightly and with them the episodes: keep the nodes alike.
#
# This uses Ray's on-premise provider (machines you already have, reachable by ssh); a cloud
# provider (aws, gcp, azure) takes the same setup and start commands with its own `provider`
# and `available_node_types` sections (Ray's cluster launcher documentation).

cluster_name: clutterbt-bench

provider:
  type: local
  head_ip: bench-head.example # the machine that runs the benchmark's driver and Ray's head
  worker_ips: [bench-1.example, bench-2.example, bench-3.example]

auth:
  ssh_user: ubuntu
  ssh_private_key: ~/.ssh/id_ed25519

# on-premise: every listed machine is a worker, always up
min_workers: 3
max_workers: 3
upscaling_speed: 1.0
idle_timeout_minutes: 30

# this checkout, on every node
file_mounts:
  ~/clutterbt: .

setup_commands:
  - sudo DEBIAN_FRONTEND=noninteractive apt-get update -qq
  - sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3.11 python3.11-venv make libusb-1.0-0 graphviz libegl1 libgl1-mesa-dri
  # the project's own set-up (torch's CPU build first), then Ray: the cluster extra
  - cd ~/clutterbt && make venv && .venv/bin/pip install --quiet -e '.[cluster]'

# One Ray CPU per core: an episode is one single-threaded task (num_cpus=1).
head_start_ray_commands:
  - ~/clutterbt/.venv/bin/ray stop
  - ulimit -n 65536; ~/clutterbt/.venv/bin/ray start --head --port=6379 --num-cpus=$(nproc) --autoscaling-config=~/ray_bootstrap_config.yaml

worker_start_ray_commands:
  - ~/clutterbt/.venv/bin/ray stop
  - ulimit -n 65536; ~/clutterbt/.venv/bin/ray start --address=$RAY_HEAD_IP:6379 --num-cpus=$(nproc)
