#!/usr/bin/env bash
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
#
# Run an OpenVINS you have built (ROS 1, catkin) on a rendered dataset and score it.
# (Building OpenVINS is its own documentation's business: this script only runs it.)
#
#   tools/openvins/run.sh OUT --devel DEVEL [--images A|B] [--work DIR] [--init-imu-thresh X]
#                         [--low-contrast]
#
# OUT: a dataset with OUT/bag (uw-dataset generate). DEVEL: the catkin devel folder of your
# OpenVINS build (it has setup.bash and lib/ov_msckf/ros1_serial_msckf). It writes the
# OpenVINS files (uw-dataset estimator-config), converts the bag to ROS 1 (Noetic's
# types), starts a private roscore, runs ros1_serial_msckf over the bag while
# pose_to_tum.py records /ov_msckf/poseimu, and scores the estimate with
# `uw-dataset evaluate --align posyaw` into OUT/evaluation/openvins[_B].json.
# --low-contrast: the front end that tracked config/vio.yaml to its end in
# docs/benchmarking.md (FAST threshold 8, 300 points, a 4x3 grid, CLAHE; static
# initialisation with zero-velocity updates at the start, 10 px disparity) instead of
# the example's. Needs uw-dataset on PATH (or UW_DATASET=...), ROS 1's roscore, and rospy
# in python3 (or ROS_PYTHON=...).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="" devel="" images=A work="" thresh="" low=""
while [ $# -gt 0 ]; do
  case "$1" in
    --devel) devel="$2"; shift 2 ;;
    --images) images="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --init-imu-thresh) thresh="$2"; shift 2 ;;
    --low-contrast) low=1; shift ;;
    -*) echo "run.sh: unknown option $1" >&2; exit 2 ;;
    *) out="$1"; shift ;;
  esac
done
uw="${UW_DATASET:-uw-dataset}"
[ -n "$out" ] && [ -d "$out/bag" ] || { echo "run.sh: OUT/bag missing (give a rendered dataset)" >&2; exit 2; }
[ -x "$devel/lib/ov_msckf/ros1_serial_msckf" ] || { echo "run.sh: --devel: no lib/ov_msckf/ros1_serial_msckf in '$devel'" >&2; exit 2; }
case "$images" in A) topic=/cam0/image_raw; name=openvins ;; B) topic=/cam0/uniform; name=openvins_B ;;
  *) echo "run.sh: --images A or B" >&2; exit 2 ;; esac
work="${work:-$out/openvins_$images}"
rm -rf "$work" && mkdir -p "$work"
"$uw" -q estimator-config "$out" --for openvins -o "$work/config" > /dev/null
sed -i "s|rostopic: \"/cam0/image_raw\"|rostopic: \"$topic\"|" "$work/config/kalibr_imucam_chain.yaml"
[ -z "$thresh" ] || sed -i "s|^init_imu_thresh: .*|init_imu_thresh: $thresh|" "$work/config/estimator_config.yaml"
if [ -n "$low" ]; then
  sed -i -e 's|^fast_threshold: .*|fast_threshold: 8|' -e 's|^num_pts: .*|num_pts: 300|' \
    -e 's|^grid_x: .*|grid_x: 4|' -e 's|^grid_y: .*|grid_y: 3|' \
    -e 's|^histogram_method: .*|histogram_method: "CLAHE"|' -e 's|^try_zupt: .*|try_zupt: true|' \
    -e 's|^zupt_only_at_beginning: .*|zupt_only_at_beginning: true|' \
    -e 's|^init_max_disparity: .*|init_max_disparity: 10|' "$work/config/estimator_config.yaml"
  for key in fast_threshold num_pts grid_x grid_y histogram_method try_zupt zupt_only_at_beginning \
      init_max_disparity; do
    grep -q "^$key: " "$work/config/estimator_config.yaml" || {
      echo "run.sh: --low-contrast: no $key in the generated estimator_config.yaml" >&2; exit 2; }
  done
fi
"$uw" -q convert "$out/bag" "$work/seq.bag"
set +u; source "$devel/setup.bash"; set -u
export ROS_MASTER_URI="http://127.0.0.1:${UW_ROS_PORT:-11399}" ROS_IP=127.0.0.1
# (its own process group: roscore leaves rosmaster running when only it is killed)
setsid roscore -p "${UW_ROS_PORT:-11399}" > "$work/roscore.log" 2>&1 & core=$!
trap 'kill ${rec:-} 2>/dev/null || true; kill -INT -- -$core 2>/dev/null || true; sleep 1
      kill -- -$core 2>/dev/null || true' EXIT
sleep 4
"${ROS_PYTHON:-python3}" "$here/pose_to_tum.py" "$work/estimate.tum" > "$work/recorder.log" 2>&1 & rec=$!
sleep 2
start=$(date +%s)
"$devel/lib/ov_msckf/ros1_serial_msckf" __name:=ov_msckf _path_bag:="$work/seq.bag" \
  _config_path:="$work/config/estimator_config.yaml" > "$work/openvins.log" 2>&1 || \
  echo "run.sh: ros1_serial_msckf exited with $? (log: $work/openvins.log)" >&2
echo "openvins: $(( $(date +%s) - start )) s, $(cat "$work/estimate.tum" 2>/dev/null | wc -l) poses" >&2
sleep 2
[ -s "$work/estimate.tum" ] || { echo "run.sh: OpenVINS published no pose (log: $work/openvins.log)" >&2; exit 1; }
"$uw" evaluate "$out" --estimate "$work/estimate.tum" --format tum --frame body \
  --align posyaw --name "$name"
