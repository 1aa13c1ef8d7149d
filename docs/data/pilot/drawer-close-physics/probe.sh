#!/usr/bin/env bash
# Success of three Rust SAC drawer-close policies over MT1 seed 0's 50 drawer positions under changed physics
# (issue 19 item 5; docs/studies/fidelity.md, "What remains" 3). A pilot build: apply probe.patch (environment
# overrides of the contact softness and the gripper's friction, and the example mt1_success), then
#   bash docs/data/pilot/drawer-close-physics/probe.sh /tmp/dc   # policies in /tmp/dc/s{0,1,2}/policy.safetensors
# The policies: rapierworld train --agent sac --task drawer-close --steps 30000 --seed K --net-arch 64,64 --fingers kinematic
#   --learning-starts 1000 --eval-every 5000 --out /tmp/dc/sK   (K = 0, 1, 2; trained with the unpatched model)
set -euo pipefail
dir=$1
cargo build --release -q -p rapierworld-agents --example mt1_success
for cfg in "RW_CONTACT_HZ=300 RW_STATIC_HZ=600" "RW_CONTACT_HZ=100 RW_STATIC_HZ=200" "RW_CONTACT_HZ=30 RW_STATIC_HZ=60" \
           "RW_CONTACT_HZ=5 RW_STATIC_HZ=10" "RW_GRIP_FRICTION_MUL=2" "RW_SUBSTEPS=8" "RW_SUBSTEPS=12" "RW_SUBSTEPS=16" \
           "RW_SUBSTEPS=32"; do
  echo "## $cfg"
  for s in 0 1 2; do env $cfg ./target/release/examples/mt1_success "$dir/s$s/policy.safetensors" 0; done
done
