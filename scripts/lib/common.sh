# Shared by scripts/demo and scripts/test: environment and Debian packages.
# Sourced, not run.

# Debian's python3 must come first (a pyenv/conda python3 breaks catkin and rostest).
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
export ROS_HOME=${ROS_HOME:-/tmp/visualloc_ros_home}
export ROS_HOSTNAME=${ROS_HOSTNAME:-localhost}
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
JOBS=${JOBS:-$(nproc 2>/dev/null || echo 2)}
# ccache when the machine has it (it is not installed by these scripts): a
# rebuild then costs what changed. VISUALLOC_NO_CCACHE=1 turns it off.
if [ -d /usr/lib/ccache ] && [ -z "${VISUALLOC_NO_CCACHE:-}" ]; then
  export PATH=/usr/lib/ccache:$PATH
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$REPO}
fi

# What the ROS-free core needs to build and test.
CORE_PACKAGES="build-essential cmake libopencv-dev libeigen3-dev libapriltag-dev libceres-dev
  libyaml-cpp-dev libgtest-dev"
# What the sanitizer and fuzz steps of scripts/test need: clang with its
# sanitizer and libFuzzer runtimes, llvm-symbolizer for readable stacks.
SANITIZE_PACKAGES="clang-14 libclang-rt-14-dev llvm-14"
# What the node, the rviz plugin and their tests need in addition.
ROS_PACKAGES="catkin ros-base-dev libroscpp-dev libtf2-ros-dev libtf2-eigen-dev
  libtf2-geometry-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev
  libstd-srvs-dev libvisualization-msgs-dev libdiagnostic-msgs-dev libdiagnostic-updater-dev
  libcv-bridge-dev libimage-transport-dev librviz-dev pluginlib-dev libgmock-dev librostest-dev
  python3-rostest python3-roslaunch python3-rostopic python3-rosservice python3-tf2-ros
  python3-nav-msgs python3-sensor-msgs python3-geometry-msgs python3-diagnostic-msgs
  rosbash rviz xvfb xauth imagemagick"

# ensure_packages PKG...: installs the missing ones with apt (non-interactive).
ensure_packages() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "== installing ${#missing[@]} Debian packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "error: need root or sudo to install: ${missing[*]}" >&2; return 1; }
    sudo=sudo
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q >/dev/null
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}" >/tmp/visualloc_apt.log 2>&1 || {
    tail -20 /tmp/visualloc_apt.log >&2; echo "error: apt-get install failed (log: /tmp/visualloc_apt.log)" >&2; return 1; }
}

# build_core: the ROS-free core alone with plain CMake into build/core.
build_core() {
  mkdir -p "$REPO/build"
  cmake -S "$REPO/libvisualloc" -B "$REPO/build/core" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_DISABLE_FIND_PACKAGE_catkin=ON "$@" >"$REPO/build/core_cmake.log" 2>&1 || {
    cat "$REPO/build/core_cmake.log" >&2; return 1; }
  echo "== building the core (build/core, log build/core_make.log)"
  make -C "$REPO/build/core" -j"$JOBS" >"$REPO/build/core_make.log" 2>&1 || {
    grep -E "error|Error" "$REPO/build/core_make.log" | head -40 >&2
    echo "error: the core failed to build (build/core_make.log)" >&2; return 1; }
}
