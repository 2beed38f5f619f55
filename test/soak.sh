#!/usr/bin/env bash
# Soak run of visualloc_node (not in CI): the simulated robot drives a loop of
# the warehouse again and again for ROBOT_MIN minutes of robot time, played
# RATE times faster than real time (sim time), while test/soak_monitor.py
# samples the node's resident memory and CPU time every SAMPLE_S wall seconds
# and scores every estimate against the ground truth. It prints, per window of
# WINDOW_S of robot time, the position RMSE / max error, the node's RSS and
# CPU, and at the end the node's diagnostics counters (drops, resets).
#
# The lap (one dataset, rendered once) starts and ends at rest at (20, 3.5)
# heading east, so the sim node's ~loop_continue plays it end to end with the
# clock and the odometry going on (no time jump, no reset): one continuous
# run, the odometry drifting as it would.
#
# usage: test/soak.sh <catkin workspace> [ROBOT_MIN=30] [RATE=4] [WINDOW_S=300] [SAMPLE_S=5]
#   e.g. test/soak.sh build/ws 30 4
set -eo pipefail
WS=$(cd "${1:?usage: $0 <catkin workspace> [robot_min] [rate] [window_s] [sample_s]}" && pwd)
ROBOT_MIN=${2:-30}
RATE=${3:-4}
WINDOW_S=${4:-300}
SAMPLE_S=${5:-5}
HERE=$(cd "$(dirname "$0")" && pwd)
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
export ROS_HOME=${ROS_HOME:-/tmp/visualloc_soak_ros_home}
export ROS_HOSTNAME=localhost
set +u
source "$WS/devel/setup.bash"
PORT=$((20000 + RANDOM % 10000))
export ROS_MASTER_URI=http://localhost:$PORT
TMP=$(mktemp -d /tmp/visualloc_soak_XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  sleep 2
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  [ -n "$KEEP" ] || rm -rf "$TMP"
}
trap cleanup EXIT

cat >"$TMP/soak_lap.yaml" <<'EOF'
# One lap of warehouse_loop's route, from rest mid-way along the south aisle
# back to the same pose: loopable end to end.
extends: warehouse_loop
description: one lap from (20, 3.5) heading east back to it, for soak runs
route:
  waypoints: [[20, 3.5], [36, 3.5], [36, 16.5], [4, 16.5], [4, 3.5]]
  closed: true
  laps: 1
EOF
echo "soak: simulating one lap (rendered images) into $TMP/ds"
t0=$(date +%s)
"$WS/devel/lib/visualloc/visualloc" simulate --scenario "$TMP/soak_lap.yaml" --seed 1 --out "$TMP/ds" --images \
  >"$TMP/sim.log" 2>&1 || { cat "$TMP/sim.log"; exit 1; }
echo "soak: simulated in $(( $(date +%s) - t0 )) s: $(( $(wc -l <"$TMP/ds/frames.csv") - 1 )) frames"

roscore -p "$PORT" >"$TMP/roscore.log" 2>&1 & pids+=($!)
for i in $(seq 1 50); do rostopic list >/dev/null 2>&1 && break; sleep 0.2; done
rosparam set /use_sim_time true
rosparam load "$(rospack find visualloc)/config/visualloc.yaml" /visualloc
rosrun visualloc visualloc_node __name:=visualloc _map_file:="$TMP/ds/map.yaml" _rig_file:="$TMP/ds/rig.yaml" \
  >"$TMP/node.log" 2>&1 & NODE=$!; pids+=($NODE)
rosrun visualloc visualloc_sim_node __name:=visualloc_sim _dataset_dir:="$TMP/ds" _loop:=true _loop_continue:=true \
  _rate:="$RATE" >"$TMP/simnode.log" 2>&1 & pids+=($!)
echo "soak: $ROBOT_MIN min of robot time at rate $RATE (node pid $NODE; nproc $(nproc), load $(cut -d' ' -f1-3 /proc/loadavg))"
/usr/bin/python3 "$HERE/soak_monitor.py" "$NODE" "$((ROBOT_MIN * 60))" "$WINDOW_S" "$SAMPLE_S" "$TMP/samples.csv"
echo "soak: load at the end $(cut -d' ' -f1-3 /proc/loadavg); node warnings: $(grep -c WARN "$TMP/node.log" || true)"
grep WARN "$TMP/node.log" | sort | uniq -c | sort -rn | head -5 || true
