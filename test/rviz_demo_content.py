"""The content check of test/rviz_demo_test.sh (rviz_demo_check.py check --content).

From the rviz config's fixed view (an rviz/Orbit in the fixed frame "map":
eye, focal point, vertical field of view) and the 3-D view's place in the
screenshot (the rectangle of the background colour), projects
  - each tag of map.yaml (T_map_tag, its size: corners at (+-s/2, +-s/2, 0) in
    the tag frame, doc/formats.md): its centre must show a tag colour (used,
    rejected or unseen; the face is unlit, so exactly that colour), and at
    least one tag the localizer used just before the shot the used colour;
  - each camera of rig.yaml at the localizer's pose of the shot (tf map ->
    base frame, recorded just before and after it: rviz draws the pyramids
    with the newest): its pyramid's apex must show the edge colour (unlit
    lines) and a point 0.6 Length along its optical axis (z of the optical
    frame) the pyramid (the translucent face colour over the background, or
    an edge: seen from behind, the axis projects near the edges);
and checks that those colours are absent where nothing is: no pixel of a tag
colour outside the projected tags (a few px around them), none of a pyramid
edge colour farther from an apex than the pyramid's Length projects.
Units: metres and radians in the map frame, pixels in the screenshot (x right,
y down, the centre of pixel (0, 0) at (0, 0)). Pure Python (no numpy here).
"""
import json
import math
import re

import yaml

TOL = 10          # colour tolerance per channel (unlit faces and lines: exact up to rounding)
MIN_TAG_PX = 5.0  # tags projecting smaller (shortest edge) are not checked
MARGIN_PX = 4     # around a projected tag or apex: antialiasing, the border line, the shot's motion


def vsub(a, b): return [a[i] - b[i] for i in range(3)]
def vadd(a, b): return [a[i] + b[i] for i in range(3)]
def vmul(a, k): return [a[i] * k for i in range(3)]
def dot(a, b): return sum(a[i] * b[i] for i in range(3))
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
def unit(a):
    n = math.sqrt(dot(a, a))
    return [v / n for v in a]


def rotate(q, v):
    """Rotates v by the unit quaternion q = [x, y, z, w]."""
    x, y, z, w = q
    u = [x, y, z]
    t = vmul(cross(u, v), 2.0)
    return vadd(vadd(v, vmul(t, w)), cross(u, t))


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz]


def view_value(config_text, key):
    """A number of the config's current view (`key: value` under Views/Current)."""
    views = config_text[config_text.index("Views:"):]
    m = re.search(r"^\s*%s:\s*([-0-9.eE]+)\s*$" % re.escape(key), views, re.M)
    if not m:
        raise ValueError("the rviz config's view has no '%s'" % key)
    return float(m.group(1))


class OrbitView:
    """rviz/Orbit's camera: eye = focal + distance (cos yaw cos pitch, sin yaw cos pitch, sin pitch),
    looking at the focal point with z up; vertical field of view `fov` over the viewport's height."""

    def __init__(self, config_text, viewport):
        views = config_text[config_text.index("Views:"):]
        cls = re.search(r"^\s*Class:\s*(\S+)", views, re.M).group(1)
        target = re.search(r"^\s*Target Frame:\s*(\S+)", views, re.M)
        if cls != "rviz/Orbit" or not target or target.group(1) not in ("map", "<Fixed"):
            raise ValueError("the content check needs an rviz/Orbit view with Target Frame map (got %s)" % cls)
        fp = views[views.index("Focal Point:"):]
        focal = [float(re.search(r"^\s*%s:\s*([-0-9.eE]+)" % k, fp, re.M).group(1)) for k in "XYZ"]
        d, yaw, pitch = view_value(config_text, "Distance"), view_value(config_text, "Yaw"), view_value(config_text, "Pitch")
        self.fov = view_value(config_text, "Field of View")
        self.eye = vadd(focal, vmul([math.cos(yaw) * math.cos(pitch), math.sin(yaw) * math.cos(pitch), math.sin(pitch)], d))
        self.fwd = unit(vsub(focal, self.eye))
        self.right = unit(cross(self.fwd, [0.0, 0.0, 1.0]))
        self.up = cross(self.right, self.fwd)
        x0, y0, x1, y1 = viewport
        self.viewport = viewport
        self.cx, self.cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        self.f = 0.5 * (y1 - y0 + 1) / math.tan(0.5 * self.fov)

    def depth(self, p):
        return dot(vsub(p, self.eye), self.fwd)

    def project(self, p):
        """Pixel (u, v) of the map point p, or None behind the eye."""
        d = vsub(p, self.eye)
        z = dot(d, self.fwd)
        if z < 0.1:
            return None
        return (self.cx + self.f * dot(d, self.right) / z, self.cy - self.f * dot(d, self.up) / z)

    def inside(self, uv, margin=0):
        x0, y0, x1, y1 = self.viewport
        return uv is not None and x0 + margin <= uv[0] <= x1 - margin and y0 + margin <= uv[1] <= y1 - margin


class Shot:
    def __init__(self, image):
        self.w, self.h, self.rgb = image

    def px(self, x, y):
        i = 3 * (self.w * y + x)
        return self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]

    def window(self, u, v, r):
        for y in range(max(0, int(round(v)) - r), min(self.h, int(round(v)) + r + 1)):
            for x in range(max(0, int(round(u)) - r), min(self.w, int(round(u)) + r + 1)):
                yield self.px(x, y)


def near(p, c, tol=TOL):
    return all(abs(p[i] - c[i]) <= tol for i in range(3))


def tinted(p, colours, bg):
    """p is the pyramid colours drawn translucent over the background bg: p - bg = a1 (c1 - bg) + a2 (c2 - bg)
    with a1, a2 >= 0 and 15 % <= a1 + a2 <= 90 % (one or two faces, of one pyramid or of both where they
    overlap), up to 12 per channel."""
    d1, d2 = [[c[i] - bg[i] for i in range(3)] for c in colours]
    e = [p[i] - bg[i] for i in range(3)]
    # Least squares over the two directions (2x2 normal equations), clamped at 0.
    a11, a12, a22 = dot(d1, d1), dot(d1, d2), dot(d2, d2)
    b1, b2 = dot(d1, e), dot(d2, e)
    det = a11 * a22 - a12 * a12
    best = None
    for a1, a2 in ([(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det] if det else [0, 0],
                   [b1 / a11, 0.0], [0.0, b2 / a22]):
        if a1 < 0 or a2 < 0 or not 0.15 <= a1 + a2 <= 0.9:
            continue
        r = max(abs(e[i] - a1 * d1[i] - a2 * d2[i]) for i in range(3))
        best = r if best is None else min(best, r)
    return best is not None and best <= 12


def refine_viewport(shot, coarse, bg):
    """The exact rectangle of the background colour around the coarse (every 2nd pixel) one."""
    x0, y0, x1, y1 = coarse

    def col_has(x):
        return 0 <= x < shot.w and any(shot.px(x, y) == bg for y in range(y0, y1 + 1, 3))

    def row_has(y):
        return 0 <= y < shot.h and any(shot.px(x, y) == bg for x in range(x0, x1 + 1, 3))
    while col_has(x0 - 1): x0 -= 1
    while col_has(x1 + 1): x1 += 1
    while row_has(y0 - 1): y0 -= 1
    while row_has(y1 + 1): y1 += 1
    return x0, y0, x1, y1


def load_tags(map_path):
    m = yaml.safe_load(open(map_path))
    size0 = float(m.get("default_size", 0))
    tags = []
    for t in m["tags"]:
        s = float(t.get("size", size0))
        c, q = [float(v) for v in t["position"]], [float(v) for v in t["orientation"]]
        corners = [vadd(c, rotate(q, [sx * s / 2, sy * s / 2, 0.0])) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        tags.append({"id": int(t["id"]), "centre": c, "corners": corners})
    return tags


def check(config, image, coarse_viewport, map_path, rig_path, pose_path, display_block, config_color):
    problems = []
    shot = Shot(image)
    bg = config_color(config, "Background Color")
    tag_block, cam_block = display_block(config, "visualloc/TagMapDisplay"), display_block(config, "visualloc/CameraViewDisplay")
    used_c = config_color(tag_block, "Used Color")
    tag_colours = [used_c, config_color(tag_block, "Rejected Color"), config_color(tag_block, "Unseen Color")]
    edge_colours = [config_color(cam_block, "Color"), config_color(cam_block, "Active Color")]
    length = float(re.search(r"^\s*Length:\s*([-0-9.eE]+)", cam_block, re.M).group(1))
    viewport = refine_viewport(shot, coarse_viewport, bg)
    view = OrbitView(config, viewport)
    x0, y0, x1, y1 = viewport
    print("rviz_demo_content: 3-D view %dx%d px at (%d, %d), eye (%.2f, %.2f, %.2f) m, f %.1f px" %
          (x1 - x0 + 1, y1 - y0 + 1, x0, y0, view.eye[0], view.eye[1], view.eye[2], view.f))

    # The pyramids: apex and axis at the poses of the shot.
    pose = json.load(open(pose_path))
    rig = yaml.safe_load(open(rig_path))
    apexes = []  # (camera name, [apex uv per pose], radius px, [axis point uv per pose])
    for cam in rig["cameras"]:
        uvs, axis_uvs, radius = [], [], 0.0
        for key in ("before", "after"):
            T = pose[key]
            q = qmul(T["orientation"], [float(v) for v in cam["orientation"]])
            apex = vadd(T["position"], rotate(T["orientation"], [float(v) for v in cam["position"]]))
            axis = vadd(apex, rotate(q, [0.0, 0.0, 0.6 * length]))
            uvs.append(view.project(apex))
            axis_uvs.append(view.project(axis))
            z = view.depth(apex)
            radius = max(radius, view.f * length / max(z - length, 0.1) + MARGIN_PX)
        apexes.append((cam["name"], uvs, radius, axis_uvs))

    def in_pyramid_bound(uv):
        return any(a is not None and math.hypot(uv[0] - a[0], uv[1] - a[1]) <= r
                   for _, uvs, r, _ in apexes for a in uvs)

    # Tags drawn at their projections.
    checked, missing, boxes, used_seen = [], [], [], []
    for t in load_tags(map_path):
        cs = [view.project(c) for c in t["corners"]]
        if any(c is None for c in cs):
            continue
        boxes.append((min(c[0] for c in cs) - MARGIN_PX, min(c[1] for c in cs) - MARGIN_PX,
                      max(c[0] for c in cs) + MARGIN_PX, max(c[1] for c in cs) + MARGIN_PX))
        centre = view.project(t["centre"])
        edge = min(math.hypot(cs[k][0] - cs[(k + 1) % 4][0], cs[k][1] - cs[(k + 1) % 4][1]) for k in range(4))
        if edge < MIN_TAG_PX or not view.inside(centre, MARGIN_PX) or in_pyramid_bound(centre):
            continue
        window = list(shot.window(centre[0], centre[1], 1))
        if sum(1 for p in window if any(near(p, c) for c in tag_colours)) >= 5:
            checked.append(t["id"])
            if t["id"] in pose["used_ids"] and sum(1 for p in window if near(p, used_c)) >= 5:
                used_seen.append(t["id"])
        else:
            missing.append("tag %d at (%.0f, %.0f): %s" % (t["id"], centre[0], centre[1], window[4]))
    print("rviz_demo_content: tags drawn where projected: %s; in the used colour: %s (in use at the shot: %s)" %
          (checked, used_seen, pose["used_ids"]))
    if missing:
        problems.append("tags not drawn where their poses project: " + "; ".join(missing))
    if len(checked) < 5:
        problems.append("only %d tags large enough in the fixed view to be checked (need 5)" % len(checked))
    if pose["used_ids"] and not used_seen:
        problems.append("none of the tags in use %s shows the used colour at its projection" % pose["used_ids"])

    # Pyramids drawn at their apexes, opening along the optical axis.
    for name, uvs, radius, axis_uvs in apexes:
        if not all(view.inside(uv, MARGIN_PX) for uv in uvs):
            problems.append("camera %s: its apex %s is not in the fixed view" % (name, uvs))
            continue
        u0, u1 = min(uv[0] for uv in uvs), max(uv[0] for uv in uvs)
        v0, v1 = min(uv[1] for uv in uvs), max(uv[1] for uv in uvs)
        r = MARGIN_PX + int(math.ceil(max(u1 - u0, v1 - v0) / 2))
        edge_px = sum(1 for p in shot.window(0.5 * (u0 + u1), 0.5 * (v0 + v1), r) if any(near(p, c) for c in edge_colours))
        face_px = 0
        for uv in axis_uvs:
            if view.inside(uv, 2):
                face_px += sum(1 for p in shot.window(uv[0], uv[1], 1)
                               if tinted(p, edge_colours, bg) or any(near(p, c) for c in edge_colours))
        print("rviz_demo_content: camera %s: apex at (%.0f, %.0f) px: %d edge pixels; %d pyramid pixels on its axis" %
              (name, uvs[0][0], uvs[0][1], edge_px, face_px))
        if edge_px < 3:
            problems.append("camera %s: no pyramid edge at its apex (%.0f, %.0f)" % (name, uvs[0][0], uvs[0][1]))
        if face_px < 3:
            problems.append("camera %s: no pyramid (face or edge) along its optical axis at %s" % (name, axis_uvs))

    # Absent where nothing is.
    stray_tag = stray_edge = 0
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            p = shot.px(x, y)
            if p == bg:
                continue
            if any(near(p, c) for c in tag_colours) and not any(b[0] <= x <= b[2] and b[1] <= y <= b[3] for b in boxes):
                stray_tag += 1
            if any(near(p, c) for c in edge_colours) and not in_pyramid_bound((x, y)):
                stray_edge += 1
    print("rviz_demo_content: pixels of a tag colour away from every tag: %d; of a pyramid edge colour away "
          "from every pyramid: %d" % (stray_tag, stray_edge))
    if stray_tag > 20:
        problems.append("%d pixels of a tag colour where no tag projects" % stray_tag)
    if stray_edge > 20:
        problems.append("%d pixels of a pyramid colour where no pyramid projects" % stray_edge)
    return problems
