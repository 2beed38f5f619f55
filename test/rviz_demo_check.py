#!/usr/bin/python3
"""Helpers of test/rviz_demo_test.sh (the rviz plugin's end-to-end test).

  rviz_demo_check.py shoot --out shot.png --log rviz.log [--topic T] [--timeout S]
                           [--tags N] [--pose-out shot.json] [--base-x-range MIN MAX]
      waits until the localizer has used N tags within the last 0.8 s of wall
      and of robot time (or, after --timeout, at least one; after --give-up
      it fails), the base frame's x in the fixed frame is within
      --base-x-range (m: the stretch of the drive the fixed view shows) and the latest
      status both displays logged in rviz.log is Ok (a display that lost the
      tf of the base frame is Warn), then takes a screenshot of the whole
      (virtual) screen with ImageMagick's `import -window root` while the
      displays still show those sightings; --pose-out: writes the tf
      map -> base frame just before and just after the shot and the ids in
      use (JSON), for `check --content`. A shot during which a display
      logged a change of status is taken again.
  rviz_demo_check.py check --log rviz.log --png shot.png --config X.rviz
                           [--content --map map.yaml --rig rig.yaml --pose shot.json]
      asserts that rviz loaded the plugins without errors, that both displays
      reported status Ok (and were still Ok at the end), and that the 3-D view
      in the screenshot holds pixels of the tag "used" colour and of a camera
      pyramid colour, as configured in X.rviz. With --content (X.rviz's view
      an rviz/Orbit in the fixed frame, nothing drawn but the two displays:
      test/rviz_demo_content.rviz), also that the tags and the view pyramids are
      drawn where the projection of their poses through that view says
      (rviz_demo_content.py).
Exit status 0 on success, 1 with a reason on stderr otherwise.
"""
import argparse
import re
import subprocess
import sys
import time


def fail(message):
    print("rviz_demo_check: FAIL: " + message, file=sys.stderr)
    sys.exit(1)


DISPLAYS = (("TagMapDisplay", "Tags"), ("CameraViewDisplay", "Cameras"))


def status_lines(log_path):
    """The displays' status lines of the rviz log so far: [(class, name, level, text)], oldest first."""
    try:
        log = open(log_path, errors="replace").read()
    except OSError:
        return []
    return re.findall(r'visualloc_rviz: (\w+) "([^"]*)": status (\w+) \((.*)\)', log)


def latest_levels(lines):
    """{(class, name): its latest level} of status_lines()."""
    return {(c, n): level for c, n, level, _ in lines}


def shoot(args):
    import json
    import rospy
    import tf2_ros
    from visualloc.msg import ImageDetections

    # tag id -> (wall time, robot time) of its latest use. The displays decay
    # a sighting in robot time (ros::Time::now(), /clock here), the shot is
    # taken in wall time: a tag counts as in use when both are recent.
    used = {}

    def on_detections(msg):
        for t in msg.tags:
            if t.accepted:
                used[t.id] = (time.time(), rospy.get_rostime().to_sec())

    def recent():
        # Within the displays' Decay Time (1 s in the config) in both clocks: still green.
        wall, robot = time.time(), rospy.get_rostime().to_sec()
        return sorted(i for i, (w, r) in list(used.items()) if wall - w < 0.8 and robot - r < 0.8)

    def displays_ok():
        # The displays log each change of their status: Ok once they have the
        # map / rig and detections, Warn again while the tf of the base frame
        # is missing (the localizer's first fix comes seconds after the first
        # detections on a loaded machine: a shot then has no pyramids).
        lines = status_lines(args.log)
        levels = latest_levels(lines)
        return all(levels.get(d) == "Ok" for d in DISPLAYS), len(lines)

    rospy.init_node("rviz_demo_shoot", anonymous=True, disable_signals=True)
    rospy.Subscriber(args.topic, ImageDetections, on_detections, queue_size=20)
    tf_buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(tf_buffer)

    def base_in_range():
        # The newest map -> base x within --base-x-range (m); False while there is no such tf.
        if not args.base_x_range:
            return True
        try:
            t = tf_buffer.lookup_transform(args.fixed_frame, args.base_frame, rospy.Time(0))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
            return False
        return args.base_x_range[0] <= t.transform.translation.x <= args.base_x_range[1]

    def base_pose():
        # The newest map -> base transform, as rviz draws the pyramids with it.
        t = tf_buffer.lookup_transform(args.fixed_frame, args.base_frame, rospy.Time(0), rospy.Duration(5.0))
        tr, q = t.transform.translation, t.transform.rotation
        return {"stamp": t.header.stamp.to_sec(), "position": [tr.x, tr.y, tr.z], "orientation": [q.x, q.y, q.z, q.w]}

    t0 = time.time()
    prefer_until, deadline = t0 + args.timeout, t0 + args.give_up
    tries = 0
    while True:
        # Prefer a moment with several tags in use (more of them in the
        # picture); after --timeout, one is enough; after --give-up, fail.
        while time.time() < deadline:
            n = len(recent())
            if displays_ok()[0] and (n >= args.tags or (n > 0 and time.time() >= prefer_until)) and base_in_range():
                break
            time.sleep(0.02)
        ok, n_lines = displays_ok()
        ids = recent()
        if not ok:
            fail("the displays' latest status is not Ok within %.0f s: %s" %
                 (args.give_up, latest_levels(status_lines(args.log))))
        if not ids:
            fail("no image with a used tag on %s within %.0f s" % (args.topic, args.give_up))
        if not base_in_range():
            fail("the base frame '%s' was not within x %s m of '%s' within %.0f s" %
                 (args.base_frame, args.base_x_range, args.fixed_frame, args.give_up))
        before = base_pose() if args.pose_out else None
        # rviz renders at up to 30 fps, far fewer on a loaded machine with
        # software OpenGL: a few frames later the sighting and pose are drawn.
        time.sleep(0.3)
        subprocess.run(["import", "-window", "root", args.out], check=True)
        after = base_pose() if args.pose_out else None
        ok_after, n_after = displays_ok()
        tries += 1
        if ok_after and n_after == n_lines:
            break
        # A display changed its status around the shot (it may show the
        # change or not): take another.
        if time.time() >= deadline:
            fail("the displays' status kept changing around the shot (%d tries): %s" %
                 (tries, status_lines(args.log)[n_lines:]))
        print("rviz_demo_check: a display changed its status during the shot; taking another")
    if args.pose_out:
        with open(args.pose_out, "w") as f:
            json.dump({"before": before, "after": after, "used_ids": ids}, f)
    print("rviz_demo_check: screenshot %s taken while tags %s were in use" % (args.out, ids))


def display_block(config_text, class_name):
    """The lines of the display of class `class_name` in an rviz config (its list item)."""
    lines = config_text.splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"^(\s*)- Class: %s\s*$" % re.escape(class_name), line)
        if m:
            indent = len(m.group(1))
            block = [line]
            for nxt in lines[i + 1:]:
                if nxt.strip() and len(nxt) - len(nxt.lstrip()) <= indent:
                    break
                block.append(nxt)
            return "\n".join(block)
    fail("demo.rviz has no display of class %s" % class_name)


def config_color(config_text, key):
    """The 'R; G; B' value of the first `key:` line of (a block of) an rviz config."""
    m = re.search(r"^\s*(?:- )?%s:\s*(\d+);\s*(\d+);\s*(\d+)\s*$" % re.escape(key), config_text, re.M)
    if not m:
        fail("demo.rviz has no '%s' colour" % key)
    return tuple(int(v) for v in m.groups())


def read_ppm(png):
    """The screenshot as (width, height, bytes RGB), via ImageMagick."""
    ppm = subprocess.run(["convert", png, "-depth", "8", "ppm:-"], check=True, stdout=subprocess.PIPE).stdout
    m = re.match(rb"P6\s+(\d+)\s+(\d+)\s+(\d+)\s", ppm)
    if not m or int(m.group(3)) != 255:
        fail("cannot read %s as an 8-bit image" % png)
    w, h = int(m.group(1)), int(m.group(2))
    data = ppm[m.end():]
    if len(data) < 3 * w * h:
        fail("truncated image data in %s" % png)
    return w, h, data


def check(args):
    log = open(args.log, errors="replace").read()
    lines = status_lines(args.log)
    config = open(args.config).read()
    problems = []

    # 1. Plugins loaded, no display errors.
    for pattern in ("PluginlibFactory", "failed to load", "Failed to load", "status Error"):
        for line in log.splitlines():
            if pattern in line:
                problems.append("rviz log: " + line.strip())
    for line in log.splitlines():
        if "[ERROR]" in line:
            problems.append("rviz log error: " + line.strip())

    # 2. Each display became Ok, and its last reported level is Ok.
    for cls, name in DISPLAYS:
        levels = [level for c, n, level, _ in lines if (c, n) == (cls, name)]
        if "Ok" not in levels:
            problems.append('%s "%s" never reported status Ok (levels: %s)' % (cls, name, levels))
        elif levels[-1] != "Ok":
            problems.append('%s "%s" ended in status %s' % (cls, name, levels[-1]))
        else:
            print("rviz_demo_check: %s \"%s\": status Ok" % (cls, name))

    # 3. The 3-D view (the only area painted in the background colour) shows
    #    tags in the "used" colour and camera pyramids (edges are unlit, so
    #    they are drawn in exactly their configured colour).
    w, h, rgb = read_ppm(args.png)
    background = config_color(config, "Background Color")
    tags = display_block(config, "visualloc/TagMapDisplay")
    cameras = display_block(config, "visualloc/CameraViewDisplay")
    targets = {
        "tag used": [config_color(tags, "Used Color")],
        "camera pyramid": [config_color(cameras, "Active Color"), config_color(cameras, "Color")],
    }
    tol = 8
    x0, y0, x1, y1 = w, h, -1, -1
    for y in range(0, h, 2):
        row = rgb[3 * w * y:3 * w * (y + 1)]
        for x in range(0, w, 2):
            if tuple(row[3 * x:3 * x + 3]) == background:
                x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x), max(y1, y)
    if x1 < 0:
        problems.append("no pixel of the background colour %s: the 3-D view is not in the screenshot" %
                        (background,))
    else:
        counts = dict.fromkeys(targets, 0)
        for y in range(y0, y1 + 1):
            row = rgb[3 * w * y:3 * w * (y + 1)]
            for x in range(x0, x1 + 1):
                p = row[3 * x:3 * x + 3]
                for what, colours in targets.items():
                    if any(all(abs(p[i] - c[i]) <= tol for i in range(3)) for c in colours):
                        counts[what] += 1
        print("rviz_demo_check: 3-D view %dx%d px at (%d, %d); pixels: %s" %
              (x1 - x0 + 1, y1 - y0 + 1, x0, y0, counts))
        minimum = {"tag used": args.min_tag_px, "camera pyramid": args.min_pyramid_px}
        for what, n in counts.items():
            if n < minimum[what]:
                problems.append("only %d pixels of the %s colour in the 3-D view (need %d)" %
                                (n, what, minimum[what]))
        if args.content:
            import rviz_demo_content
            problems += rviz_demo_content.check(config, (w, h, rgb), (x0, y0, x1, y1), args.map, args.rig, args.pose,
                                           display_block, config_color)
    if problems:
        fail("\n  " + "\n  ".join(problems))
    print("rviz_demo_check: OK")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("shoot")
    s.add_argument("--out", required=True)
    s.add_argument("--topic", default="/visualloc/detections")
    s.add_argument("--timeout", type=float, default=60.0)
    s.add_argument("--tags", type=int, default=3, help="wait for this many tags in use (until --timeout)")
    s.add_argument("--give-up", type=float, default=120.0,
                   help="fail when no shot could be taken within this many seconds (wall time)")
    s.add_argument("--pose-out", help="write the tf of the base frame around the shot here (JSON)")
    s.add_argument("--log", required=True, help="rviz's log: shoot while both displays' latest status is Ok")
    s.add_argument("--fixed-frame", default="map")
    s.add_argument("--base-frame", default="base_link")
    s.add_argument("--base-x-range", type=float, nargs=2, metavar=("MIN", "MAX"),
                   help="shoot only while the base frame's x in the fixed frame is within [MIN, MAX] m")
    c = sub.add_parser("check")
    c.add_argument("--log", required=True)
    c.add_argument("--png", required=True)
    c.add_argument("--config", required=True)
    c.add_argument("--min-tag-px", type=int, default=40)
    c.add_argument("--min-pyramid-px", type=int, default=200)
    c.add_argument("--content", action="store_true", help="check where the tags and pyramids are drawn")
    c.add_argument("--map", help="--content: the map.yaml the localizer publishes")
    c.add_argument("--rig", help="--content: the rig.yaml")
    c.add_argument("--pose", help="--content: shoot's --pose-out")
    args = p.parse_args()
    if args.command == "check" and args.content and not (args.map and args.rig and args.pose):
        p.error("--content needs --map, --rig and --pose")
    shoot(args) if args.command == "shoot" else check(args)


if __name__ == "__main__":
    main()
