#!/usr/bin/env bash
# Measures the CPU load of visualloc_node: two cameras at 15 Hz (640x480) and
# odometry at 50 Hz, played by visualloc_sim_node from a simulated
# warehouse_loop (sim time, rate 1). CPU = (utime + stime) of the node's
# process from /proc/<pid>/stat over the window, in % of one core; also the
# images processed vs dropped (from the node's diagnostics), since a starved
# node drops images and would look cheaper than it is.
# usage: test/measure_node_cpu.sh <catkin workspace> [window_s=30] [extra node params...]
#   e.g. test/measure_node_cpu.sh /tmp/ws 30 _detector/decimate:=2.0
set -eo pipefail
WS=${1:?usage: $0 <catkin workspace> [window_s] [node params]}
WINDOW=${2:-30}
shift 2 || true
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
export ROS_HOME=${ROS_HOME:-/tmp/visualloc_cpu_ros_home}
export ROS_HOSTNAME=localhost
set +u
source "$WS/devel/setup.bash"
PORT=$((20000 + RANDOM % 10000))
export ROS_MASTER_URI=http://localhost:$PORT
TMP=$(mktemp -d /tmp/visualloc_cpu_XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done; sleep 2; rm -rf "$TMP"; }
trap cleanup EXIT

DURATION=$((WINDOW + 25))
"$WS/devel/lib/visualloc/visualloc" simulate --scenario warehouse_loop --seed 1 --out "$TMP/ds" --images \
  --duration "$DURATION" >"$TMP/sim.log" 2>&1
roscore -p "$PORT" >"$TMP/roscore.log" 2>&1 & pids+=($!)
for i in $(seq 1 50); do rostopic list >/dev/null 2>&1 && break; sleep 0.2; done
rosparam set /use_sim_time true
rosparam load "$(rospack find visualloc)/config/visualloc.yaml" /visualloc
rosrun visualloc visualloc_node __name:=visualloc _map_file:="$TMP/ds/map.yaml" _rig_file:="$TMP/ds/rig.yaml" "$@" \
  >"$TMP/node.log" 2>&1 & NODE=$!; pids+=($NODE)
rosrun visualloc visualloc_sim_node __name:=visualloc_sim _dataset_dir:="$TMP/ds" >"$TMP/simnode.log" 2>&1 & pids+=($!)
sleep 10   # start delay + initialization
ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
HZ=$(getconf CLK_TCK)
t0=$(ticks $NODE); w0=$(date +%s.%N)
rostopic echo -n 1 /diagnostics >"$TMP/diag0.txt" 2>/dev/null || true
sleep "$WINDOW"
t1=$(ticks $NODE); w1=$(date +%s.%N)
rostopic echo -n 1 /diagnostics >"$TMP/diag1.txt" 2>/dev/null || true
cpu=$(echo "($t1 - $t0) / $HZ / ($w1 - $w0) * 100" | bc -l)
count() { grep -A1 "key: \"$2\"" "$1" | grep value | sed 's/.*value: "\(.*\)"/\1/'; }
echo "visualloc_node CPU: $(printf %.1f "$cpu") % of one core over $(printf %.1f "$(echo "$w1 - $w0" | bc -l)") s (nproc $(nproc), load $(cut -d' ' -f1-3 /proc/loadavg))"
for key in "images_received" "images_processed" "images_dropped (worker busy)" "full_frame_searches" "mean_cpu_ms_per_image" "mean_detect_ms" "mean_fuse_ms"; do
  echo "  $key (left, right; at start -> end of window): $(count "$TMP/diag0.txt" "$key" | tr '\n' ' ')-> $(count "$TMP/diag1.txt" "$key" | tr '\n' ' ')"
done
