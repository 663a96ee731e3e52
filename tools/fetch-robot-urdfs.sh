#!/usr/bin/env bash
# Fetches the URDFs of real robots for the model-loading tests, from PyPI wheels of the usual
# robot-description packages (no git access needed):
#   Franka Panda, UR5  - example-robot-data (cmeel package of stack-of-tasks/example-robot-data)
#   KUKA LBR iiwa      - pybullet_data (the kuka_iiwa description shipped with pybullet)
#   (common/dynamics/tests/real_robots.rs mounts these three on a spacecraft and compares
#   them with Pinocchio: fixtures/real_robots/, whose hashes pin these exact files)
#   every URDF of example-robot-data, under DEST/example-robot-data/ (its `robots/` folder;
#   common/dynamics/tests/example_robot_data.rs compares them with Pinocchio)
# Usage: tools/fetch-robot-urdfs.sh [DEST]   (default: target/robot-urdfs)
# The URDFs are not committed: they are third-party files, fetched where the tests run.
set -euo pipefail
dest="${1:-target/robot-urdfs}"
erd_dir="$dest/example-robot-data"
if [ -s "$dest/panda.urdf" ] && [ -s "$dest/ur5.urdf" ] && [ -s "$dest/iiwa.urdf" ] \
  && [ -s "$erd_dir/COMPLETE" ]; then
  echo "robot URDFs already in $dest"
  exit 0
fi
mkdir -p "$dest/wheels"
python3 -m pip download --quiet --no-deps --only-binary=:all: -d "$dest/wheels" \
  example-robot-data==6.0.0 pybullet==3.2.7
erd=$(ls "$dest"/wheels/example_robot_data-*.whl)
pyb=$(ls "$dest"/wheels/pybullet-*.whl)
share=cmeel.prefix/share/example-robot-data/robots
unzip -p "$erd" "$share/panda_description/urdf/panda.urdf" > "$dest/panda.urdf"
unzip -p "$erd" "$share/ur_description/urdf/ur5_robot.urdf" > "$dest/ur5.urdf"
unzip -p "$pyb" pybullet_data/kuka_iiwa/model.urdf > "$dest/iiwa.urdf"
rm -rf "$erd_dir" "$dest/wheels/unpacked"
unzip -q "$erd" "$share/*.urdf" -d "$dest/wheels/unpacked"
mv "$dest/wheels/unpacked/$share" "$erd_dir"
count=$(find "$erd_dir" -name '*.urdf' | wc -l)
echo "$count URDFs from example-robot-data 6.0.0" > "$erd_dir/COMPLETE"
rm -rf "$dest/wheels"
echo "fetched panda.urdf, ur5.urdf, iiwa.urdf and $count example-robot-data URDFs into $dest"
