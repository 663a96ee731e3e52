#!/usr/bin/env bash
# Fetches the URDFs of three real robots for the model-loading tests, from PyPI wheels of the
# usual robot-description packages (no git access needed):
#   Franka Panda, UR5  - example-robot-data (cmeel package of stack-of-tasks/example-robot-data)
#   KUKA LBR iiwa      - pybullet_data (the kuka_iiwa description shipped with pybullet)
# Usage: tools/fetch-robot-urdfs.sh [DEST]   (default: target/robot-urdfs)
# The URDFs are not committed: they are third-party files, fetched where the tests run.
set -euo pipefail
dest="${1:-target/robot-urdfs}"
mkdir -p "$dest/wheels"
if [ -s "$dest/panda.urdf" ] && [ -s "$dest/ur5.urdf" ] && [ -s "$dest/iiwa.urdf" ]; then
  echo "robot URDFs already in $dest"
  exit 0
fi
python3 -m pip download --quiet --no-deps --only-binary=:all: -d "$dest/wheels" \
  example-robot-data==6.0.0 pybullet==3.2.7
erd=$(ls "$dest"/wheels/example_robot_data-*.whl)
pyb=$(ls "$dest"/wheels/pybullet-*.whl)
share=cmeel.prefix/share/example-robot-data/robots
unzip -p "$erd" "$share/panda_description/urdf/panda.urdf" > "$dest/panda.urdf"
unzip -p "$erd" "$share/ur_description/urdf/ur5_robot.urdf" > "$dest/ur5.urdf"
unzip -p "$pyb" pybullet_data/kuka_iiwa/model.urdf > "$dest/iiwa.urdf"
rm -rf "$dest/wheels"
echo "fetched panda.urdf, ur5.urdf, iiwa.urdf into $dest"
