#!/usr/bin/env python3
"""Soak monitor (test/soak.sh): samples visualloc_node while the simulated
robot drives, and prints a summary per window of robot time.

Every SAMPLE_S wall seconds: the node's resident memory (VmRSS) and CPU time
(utime + stime of /proc/PID/stat). Every estimate on /visualloc/odometry: its
position error against /ground_truth at the same stamp (linear
interpolation). Stops once ROBOT_S seconds of robot time have played.

usage: soak_monitor.py PID ROBOT_S WINDOW_S SAMPLE_S OUT_CSV
"""
import bisect
import math
import os
import sys
import time

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry


def proc_sample(pid):
    """(rss_kB, cpu_s) of a process, from /proc."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    cpu_s = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    rss = -1
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
    return rss, cpu_s


class Monitor:
    def __init__(self, window_s):
        self.window_s = window_s
        self.truth_t, self.truth_xy = [], []   # recent ground truth (stamp s, (x, y))
        self.t0 = None                         # first ground-truth stamp [s]
        self.robot_s = 0.0
        self.errors = {}                       # window -> [error m]
        self.pending = []                      # estimates newer than the truth so far
        self.diag = {}                         # status name -> (level, message, values)
        self.stale_reports = 0
        self.worst = (0.0, 0.0)                # (error m, robot time s)
        rospy.Subscriber("/ground_truth", PoseStamped, self.on_truth, queue_size=1000)
        rospy.Subscriber("/visualloc/odometry", Odometry, self.on_estimate, queue_size=1000)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics, queue_size=100)

    def on_truth(self, m):
        t = m.header.stamp.to_sec()
        if self.t0 is None:
            self.t0 = t
        if self.truth_t and t <= self.truth_t[-1]:
            return
        self.truth_t.append(t)
        self.truth_xy.append((m.pose.position.x, m.pose.position.y))
        self.robot_s = t - self.t0
        if len(self.truth_t) > 4000:  # keep the last ~40 s
            del self.truth_t[:2000]
            del self.truth_xy[:2000]
        pending, self.pending = self.pending, []
        for e in pending:
            self.score(*e)

    def on_estimate(self, m):
        self.score(m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y, True)

    def score(self, t, x, y, may_wait=False):
        i = bisect.bisect_left(self.truth_t, t)
        if i >= len(self.truth_t):
            if may_wait:
                self.pending.append((t, x, y))
            return
        if self.truth_t[i] == t:
            tx, ty = self.truth_xy[i]
        else:
            if i == 0 or self.truth_t[i] - self.truth_t[i - 1] > 0.2:
                return
            s = (t - self.truth_t[i - 1]) / (self.truth_t[i] - self.truth_t[i - 1])
            (x0, y0), (x1, y1) = self.truth_xy[i - 1], self.truth_xy[i]
            tx, ty = x0 + s * (x1 - x0), y0 + s * (y1 - y0)
        err = math.hypot(x - tx, y - ty)
        robot_t = t - self.t0
        self.errors.setdefault(int(robot_t // self.window_s), []).append(err)
        if err > self.worst[0]:
            self.worst = (err, robot_t)

    def on_diagnostics(self, a):
        for s in a.status:
            self.diag[s.name] = (s.level, s.message, {kv.key: kv.value for kv in s.values})
            if "stale" in s.message:
                self.stale_reports += 1


def main():
    pid, robot_s, window_s, sample_s = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    out_csv = sys.argv[5]
    rospy.init_node("visualloc_soak_monitor", disable_signals=True)
    mon = Monitor(window_s)
    samples = []  # (wall s, robot s, rss kB, cpu s)
    wall0 = time.time()
    while mon.robot_s < robot_s and not rospy.is_shutdown():
        if not os.path.exists("/proc/%d" % pid):
            print("soak: visualloc_node (pid %d) is gone after %.0f s of robot time" % (pid, mon.robot_s))
            sys.exit(1)
        rss, cpu = proc_sample(pid)
        samples.append((time.time() - wall0, mon.robot_s, rss, cpu))
        time.sleep(sample_s)
    rss, cpu = proc_sample(pid)
    samples.append((time.time() - wall0, mon.robot_s, rss, cpu))
    time.sleep(1.0)

    with open(out_csv, "w") as f:
        f.write("wall_s,robot_s,rss_kb,cpu_s\n")
        for s in samples:
            f.write("%.2f,%.2f,%d,%.2f\n" % s)
    wall = samples[-1][0] - samples[0][0]
    robot = samples[-1][1] - samples[0][1]
    print("soak: %.0f s of robot time in %.0f s of wall time (%.2fx), %d samples of the node every %.0f s"
          % (robot, wall, robot / wall if wall > 0 else 0.0, len(samples), sample_s))
    rss_all = [s[2] for s in samples]
    # The first sample is taken before the node localizes; RSS "start" is the
    # first sample after one minute of robot time.
    settled = [s for s in samples if s[1] >= 60.0] or samples
    print("node RSS [MB]: start %.1f (after 1 min of robot time), end %.1f, max %.1f, min %.1f"
          % (settled[0][2] / 1024, rss_all[-1] / 1024, max(rss_all) / 1024, min(rss_all) / 1024))
    cpu_total = (samples[-1][3] - samples[0][3]) / wall * 100 if wall > 0 else 0.0
    print("node CPU: %.1f %% of one core on average (wall time), %.1f %% per unit of robot time"
          % (cpu_total, cpu_total * wall / robot if robot > 0 else 0.0))
    print("%-14s %8s %10s %10s %9s %9s %8s" % ("robot time", "n", "RMSE [m]", "max [m]", "RSS [MB]", "CPU [%]", "wall [s]"))
    for w in sorted(mon.errors):
        e = mon.errors[w]
        lo, hi = w * window_s, (w + 1) * window_s
        ws = [s for s in samples if lo <= s[1] < hi]
        rss_w = max(s[2] for s in ws) / 1024 if ws else float("nan")
        cpu_w = float("nan")
        if len(ws) > 1 and ws[-1][0] > ws[0][0]:
            cpu_w = (ws[-1][3] - ws[0][3]) / (ws[-1][0] - ws[0][0]) * 100
        wall_w = ws[-1][0] - ws[0][0] if len(ws) > 1 else float("nan")
        print("%5.0f-%5.0f s %8d %10.4f %10.4f %9.1f %9.1f %8.0f"
              % (lo, hi, len(e), math.sqrt(sum(x * x for x in e) / len(e)), max(e), rss_w, cpu_w, wall_w))
    allerr = [x for e in mon.errors.values() for x in e]
    if allerr:
        print("all: %d estimates, RMSE %.4f m, max %.4f m at %.0f s of robot time"
              % (len(allerr), math.sqrt(sum(x * x for x in allerr) / len(allerr)), mon.worst[0], mon.worst[1]))
    print("diagnostics reports mentioning stale odometry: %d" % mon.stale_reports)
    for name in sorted(mon.diag):
        level, message, values = mon.diag[name]
        keys = [k for k in values if k.startswith("images_") or k in ("resets (time jumps)", "relocalizations",
                                                                       "suspicious_tags", "rejected (non-finite, out of order)")]
        print("  %s [%d] %s; %s" % (name, level, message, ", ".join("%s=%s" % (k, values[k]) for k in keys)))
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
