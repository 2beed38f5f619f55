#!/usr/bin/env bash
# The rviz plugin end to end (issues 7, 15): the simulated robot and the
# localizer (test/rviz_demo.launch) with rviz on test/rviz_demo_content.rviz
# (the demo's two plugin displays alone, and a fixed view), headless under
# Xvfb. Once the localizer has used tags it takes a screenshot (and the tf of
# the robot around it), then checks (test/rviz_demo_check.py) that rviz
# loaded the plugins without errors, that TagMapDisplay and
# CameraViewDisplay reported status Ok, and (rviz_demo_content.py) that the
# tags and the camera view pyramids are drawn where the projection of their
# poses through the fixed view says, and nothing of their colours elsewhere.
#
#   rviz_demo_test.sh [--screenshot OUT.png] [--logs DIR] [--duration S]
#
# Needs a built catkin workspace in the environment (ctest runs it through
# devel/env.sh), xvfb-run, rviz and ImageMagick. Exit 0 pass, 1 fail,
# 77 skipped (a tool is missing; ctest reports it as skipped).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)
shot="$repo/build/screenshots/demo_rviz.png"
logs=""
duration=30   # robot time played: the robot stays in the fixed view (x < 34 m)
while [ $# -gt 0 ]; do
  case "$1" in
    --screenshot) shot=$2; shift 2 ;;
    --logs) logs=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "rviz_demo_test: unknown option $1" >&2; exit 2 ;;
  esac
done

export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH   # Debian's python3 (rospy) and ImageMagick first

if [ -z "${VISUALLOC_RVIZ_IN_XVFB:-}" ]; then
  for tool in xvfb-run rviz import convert roslaunch roscore; do
    command -v "$tool" >/dev/null || { echo "rviz_demo_test: SKIP: '$tool' is not installed"; exit 77; }
  done
  [ -n "${ROS_PACKAGE_PATH:-}" ] || { echo "rviz_demo_test: FAIL: no ROS environment (source devel/setup.bash)" >&2; exit 1; }
  export VISUALLOC_RVIZ_IN_XVFB=1
  # The screen of the saved window layout (config/demo.rviz: 1280x800).
  exec xvfb-run -a -s "-screen 0 1280x800x24" "$0" --screenshot "$shot" --logs "$logs" --duration "$duration"
fi

work=$(mktemp -d /tmp/visualloc_rviz_test.XXXXXX)
[ -n "$logs" ] || logs="$work/logs"
mkdir -p "$logs" "$(dirname "$shot")"
export ROS_HOME="$work/ros_home" ROS_LOG_DIR="$logs/ros" ROS_HOSTNAME=localhost
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("localhost", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://localhost:$port"

pids=()
cleanup() {
  # Stop what this script started, newest first: SIGINT lets roslaunch stop its nodes.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -INT "${pids[$i]}" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  rm -rf "$work/sim"
}
trap cleanup EXIT

echo "rviz_demo_test: master $ROS_MASTER_URI, logs in $logs"
roscore -p "$port" >"$logs/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 100); do rostopic list >/dev/null 2>&1 && break; sleep 0.2; done
rostopic list >/dev/null 2>&1 || { echo "rviz_demo_test: FAIL: roscore did not start" >&2; exit 1; }

# rviz first, and the robot only once both displays are up and waiting for
# the localizer's map and rig: the drive plays for a fixed robot time, and an
# rviz slow to start on a loaded machine must not miss it.
config="$here/rviz_demo_content.rviz"
stdbuf -oL -eL rviz -d "$config" >"$logs/rviz.log" 2>&1 &
pids+=($!)
rviz_pid=$!
for _ in $(seq 1 1500); do   # up to 300 s of wall time (a safety net)
  kill -0 "$rviz_pid" 2>/dev/null || { echo "rviz_demo_test: FAIL: rviz exited" >&2; tail -20 "$logs/rviz.log" >&2; exit 1; }
  grep -q 'TagMapDisplay "Tags": status Warn' "$logs/rviz.log" &&
    grep -q 'CameraViewDisplay "Cameras": status Warn' "$logs/rviz.log" && break
  sleep 0.2
done
grep -q 'CameraViewDisplay "Cameras": status' "$logs/rviz.log" ||
  { echo "rviz_demo_test: FAIL: rviz did not load the displays" >&2; tail -20 "$logs/rviz.log" >&2; exit 1; }
roslaunch "$here/rviz_demo.launch" sim_dir:="$work/sim" duration_s:="$duration" >"$logs/demo.log" 2>&1 &
pids+=($!)
launch_pid=$!

# Both displays report Ok once they have the map / rig and detections.
ok=0
for _ in $(seq 1 1500); do   # up to 300 s: the simulator renders its images first
  kill -0 "$rviz_pid" 2>/dev/null || { echo "rviz_demo_test: FAIL: rviz exited" >&2; tail -20 "$logs/rviz.log" >&2; exit 1; }
  if ! kill -0 "$launch_pid" 2>/dev/null || grep -q "process has died" "$logs/demo.log"; then
    echo "rviz_demo_test: FAIL: the simulator or the localizer stopped (log: $logs/demo.log)" >&2
    grep -E "FATAL|ERROR|has died" "$logs/demo.log" >&2 || tail -20 "$logs/demo.log" >&2
    exit 1
  fi
  if grep -q 'TagMapDisplay "Tags": status Ok' "$logs/rviz.log" &&
     grep -q 'CameraViewDisplay "Cameras": status Ok' "$logs/rviz.log"; then ok=1; break; fi
  sleep 0.2
done
if [ $ok -ne 1 ]; then
  echo "rviz_demo_test: FAIL: the displays did not report status Ok" >&2
  grep visualloc_rviz "$logs/rviz.log" >&2 || true
  tail -20 "$logs/demo.log" >&2
  exit 1
fi

# shoot waits for the displays' latest status to be Ok, not just for a first
# Ok: CameraViewDisplay is Ok on the rig and detections, then Warn until the
# localizer's first fix puts the tf of base_link in rviz (8 s later in a
# loaded run), and a shot in between has no pyramids (the CI failure of
# 2026-12-17). It also waits for the robot to be in the stretch of the south
# aisle the fixed view of rviz_demo_content.rviz shows (x 6-32 m; the view
# looks along -y, so larger x is further left): two loaded runs of 4306d18
# shot it at x ~ 33 m, at the view's left edge (a camera's axis or the whole
# rig out of the view), after the simulator had rendered its images while
# playing (rviz_demo.launch now renders them first).
python3 "$here/rviz_demo_check.py" shoot --out "$shot" --log "$logs/rviz.log" --timeout 10 --give-up 200 \
  --tags 2 --pose-out "$work/shot.json" --base-x-range 6 32
sleep 1   # let late log lines (a status change after the shot) reach the log
# --content checks that a tag in use at the shot shows the used colour where
# its pose projects; how many pixels that is depends on which tags the robot
# happened to be using (tag 7 alone: 34 px), so the bare count asks only for
# some (--min-tag-px 1, not the default 40, which failed on a loaded machine).
python3 "$here/rviz_demo_check.py" check --log "$logs/rviz.log" --png "$shot" --config "$config" \
  --min-tag-px 1 --content --map "$work/sim/map.yaml" --rig "$work/sim/rig.yaml" --pose "$work/shot.json"
echo "rviz_demo_test: PASS, screenshot $shot"
