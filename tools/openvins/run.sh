#!/usr/bin/env bash
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
#
# Run an OpenVINS you have built (ROS 1, catkin) on a rendered dataset and score it.
# (Building OpenVINS is its own documentation's business: this script only runs it.)
#
#   tools/openvins/run.sh OUT --devel DEVEL [--images A|B] [--work DIR] [--init-imu-thresh X]
#
# OUT: a dataset with OUT/bag (uw-dataset generate). DEVEL: the catkin devel folder of your
# OpenVINS build (it has setup.bash and lib/ov_msckf/ros1_serial_msckf). It writes the
# OpenVINS files (uw-dataset estimator-config), converts the bag to ROS 1 (Noetic's
# types), starts a private roscore, runs ros1_serial_msckf over the bag while
# pose_to_tum.py records /ov_msckf/poseimu, and scores the estimate with
# `uw-dataset evaluate --align posyaw` into OUT/evaluation/openvins[_B].json.
# Needs uw-dataset on PATH (or UW_DATASET=...), ROS 1's roscore, and rospy in python3 (or
# ROS_PYTHON=...).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="" devel="" images=A work="" thresh=""
while [ $# -gt 0 ]; do
  case "$1" in
    --devel) devel="$2"; shift 2 ;;
    --images) images="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --init-imu-thresh) thresh="$2"; shift 2 ;;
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
"$uw" -q convert "$out/bag" "$work/seq.bag"
set +u; source "$devel/setup.bash"; set -u
export ROS_MASTER_URI="http://127.0.0.1:${UW_ROS_PORT:-11399}" ROS_IP=127.0.0.1
roscore -p "${UW_ROS_PORT:-11399}" > "$work/roscore.log" 2>&1 & core=$!
trap 'kill $core ${rec:-} 2>/dev/null || true' EXIT
sleep 4
"${ROS_PYTHON:-python3}" "$here/pose_to_tum.py" "$work/estimate.tum" > "$work/recorder.log" 2>&1 & rec=$!
sleep 2
start=$(date +%s)
"$devel/lib/ov_msckf/ros1_serial_msckf" __name:=ov_msckf _path_bag:="$work/seq.bag" \
  _config_path:="$work/config/estimator_config.yaml" > "$work/openvins.log" 2>&1 || \
  echo "run.sh: ros1_serial_msckf exited with $? (log: $work/openvins.log)" >&2
echo "openvins: $(( $(date +%s) - start )) s, $(wc -l < "$work/estimate.tum") poses" >&2
sleep 2
[ -s "$work/estimate.tum" ] || { echo "run.sh: OpenVINS published no pose (log: $work/openvins.log)" >&2; exit 1; }
"$uw" evaluate "$out" --estimate "$work/estimate.tum" --format tum --frame body \
  --align posyaw --name "$name"
