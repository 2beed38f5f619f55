#!/usr/bin/env python3
"""The README's figures: doc/figures.yaml, and the README tables made from it.

  figures.py aggregate OUT.yaml SEEDS_TEXT MEASURED...   min / max per figure over the
                                                         measured files ("key value" lines,
                                                         one file per seed) -> OUT.yaml
  figures.py render README.md FIGURES.yaml               rewrites the README's figure blocks
  figures.py check README.md FIGURES.yaml                exit 1 (with a diff) when they differ

A figure block in the README is the text between "<!-- figures:NAME -->" and
"<!-- /figures -->"; it is made by BLOCKS[NAME] below from doc/figures.yaml and
never edited by hand. scripts/benchmark runs the measurements and then
`render`; `readme_figures_test` (ctest) runs `check`; the end-to-end tests
(libvisualloc/src/testing/figures.h) check each figure against the code.
doc/figures.yaml is read and written here line by line (no YAML library
needed): `  key: {min: A, max: B}` under `figures:`.
"""
import difflib
import re
import sys

BEGIN = re.compile(r"<!-- figures:([a-z_]+) -->")
END = "<!-- /figures -->"


def read_figures(path):
    figures, meta = {}, {}
    line_re = re.compile(r"^  ([A-Za-z0-9_.]+): \{min: ([^,]+), max: ([^}]+)\}$")
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if not line or line.startswith("#") or line == "figures:":
                continue
            m = line_re.match(line)
            if m:
                figures[m.group(1)] = (float(m.group(2)), float(m.group(3)))
            elif re.match(r"^[a-z_]+: ", line):
                k, v = line.split(": ", 1)
                meta[k] = v
            else:
                sys.exit(f"{path}:{n}: not a figure line: {line!r}")
    return figures, meta


def aggregate(out_path, seeds, measured_paths):
    values = {}
    for p in measured_paths:
        with open(p) as f:
            for n, line in enumerate(f, 1):
                parts = line.split()
                if len(parts) != 2:
                    sys.exit(f"{p}:{n}: expected 'key value', got {line!r}")
                values.setdefault(parts[0], []).append(float(parts[1]))
    with open(out_path, "w") as f:
        f.write("# The README's figures, made by scripts/benchmark: do not edit by hand.\n"
                "# Per figure the smallest and the largest value over the seeds below; the README\n"
                "# tables are rendered from this file (scripts/lib/figures.py) and the tests\n"
                "# check the code against it (libvisualloc/src/testing/figures.h).\n")
        f.write(f"seeds: {seeds}\n")
        f.write("figures:\n")
        for k in sorted(values):
            v = values[k]
            f.write(f"  {k}: {{min: {min(v):.6g}, max: {max(v):.6g}}}\n")


# ---------------------------------------------------------------- formatting

def length(m):
    """A length in metres, as a person writes it."""
    if m < 0.01:
        return f"{m * 1000:.1f} mm"
    if m < 1.0:
        return f"{m * 100:.1f} cm"
    return f"{m:.2f} m"


def deg(d):
    return f"{d:.3f} deg" if d < 1 else f"{d:.2f} deg"


def seconds(s):
    return f"{s:.2f} s"


class Table:
    def __init__(self, figures):
        self.f = figures

    def get(self, key):
        if key not in self.f:
            raise KeyError(f"figure {key} is not in doc/figures.yaml: run scripts/benchmark")
        return self.f[key]

    def hi(self, key, fmt):
        """The largest value: the worst of an error, a cost, a time."""
        return fmt(self.get(key)[1])

    def lo(self, key, fmt):
        """The smallest value: the worst of a share kept."""
        return fmt(self.get(key)[0])

    def span(self, key, fmt):
        lo, hi = self.get(key)
        return f"{fmt(lo)}-{fmt(hi)}" if fmt(lo) != fmt(hi) else fmt(hi)


def block_accuracy(figs, meta):
    t = Table(figs)
    w = t.hi

    def row(scenario, inp, fusion, prefix, bold=False):
        cells = [w(prefix + ".pos_rmse_m", length), w(prefix + ".pos_max_m", length),
                 w(prefix + ".yaw_rmse_deg", deg)]
        if bold:
            cells = [f"**{c}**" for c in cells]
            fusion = f"**{fusion}**"
        return f"| {scenario} | {inp} | {fusion} | " + " | ".join(cells) + " |"

    lines = [
        f"The worst of seeds {meta.get('seeds', '?')} (doc/figures.yaml has the best too):",
        "",
        "| scenario | input | fusion | pos RMSE | pos max | yaw RMSE |",
        "|---|---|---|---|---|---|",
        row("warehouse_loop, 3 laps", "sightings", "odometry alone", "loop_sightings.odometry"),
        row("warehouse_loop, 3 laps", "sightings", "seed (2015 thesis)", "loop_sightings.seed"),
        row("warehouse_loop, 3 laps", "sightings", "ekf", "loop_sightings.ekf", bold=True),
        row("warehouse_loop, 90 s", "rendered images", "seed, same detections", "loop90_images.seed"),
        row("warehouse_loop, 90 s", "rendered images, guided detection", "ekf", "loop90_images.ekf", bold=True),
        f"| false_positives | sightings | ekf | | {w('false_positives.ekf.pos_max_m', length)} | "
        "the moved tag 3 flagged, and only it |",
        f"| kidnapped, 5 m at 100 s | sightings | ekf | back under 10 cm "
        f"{w('kidnapped.ekf.recovery_s', seconds)} after two tags are seen | | |",
        f"| bad_start, 3 m / 40 deg | sightings | ekf | back under 10 cm "
        f"{w('bad_start.ekf.recovery_s', seconds)} after two tags are seen | | |",
        f"| sparse, ~30 m aisles without tags | sightings | ekf | {w('sparse.ekf.pos_rmse_m', length)} | "
        f"{w('sparse.ekf.pos_max_m', length)} (odometry: {w('sparse.odometry.pos_max_m', length)}) | "
        f"largest correction in one step {w('sparse.ekf.largest_step_correction_m', length)} |",
        "",
        "The covariance errs on the safe side, not yet tight: the normalized estimation error squared (NEES) "
        f"averages {t.span('loop_sightings.ekf.nees', lambda x: f'{x:.2f}')} over the 3 laps from "
        f"sightings and {t.span('loop90_images.ekf.nees', lambda x: f'{x:.2f}')} over the 90 s from images, "
        "for its 3 degrees of freedom (a consistent filter gives 3; below 3 the reported uncertainty is larger "
        f"than the error made: conservative, here by {(3 / max(figs['loop_sightings.ekf.nees'][1], figs['loop90_images.ekf.nees'][1])) ** 0.5:.1f}-"
        f"{(3 / min(figs['loop_sightings.ekf.nees'][0], figs['loop90_images.ekf.nees'][0])) ** 0.5:.1f}x in sigma).",
    ]
    return "\n".join(lines)


def block_performance(figs, meta):
    t = Table(figs)
    b = "bench.images90."

    def pct(x):
        return f"{100 * x:.1f} %"

    def ratio(x):
        return f"{x:.3f}"

    lines = [
        f"The worst of seeds {meta.get('seeds', '?')}, each 90 s of `warehouse_loop` rendered "
        "(two 640x480 cameras at 15 Hz, 2,700 images), detected the four ways in one run:",
        "",
        "| detection | CPU of detection, x whole frames | d1's detections kept (same id, corners within 0.05 px) "
        "| same id | pos RMSE |",
        "|---|---|---|---|---|",
        f"| whole frame, decimate 1 (`full`) | 1 | 100 % | 100 % | {t.hi(b + 'full_pos_rmse_m', length)} |",
        f"| whole frame, decimate 2 (`d2`) | {t.hi(b + 'd2_ratio', ratio)} | {t.lo(b + 'd2_kept', pct)} "
        f"| {t.lo(b + 'd2_same_id', pct)} | {t.hi(b + 'd2_pos_rmse_m', length)} |",
        f"| **guided** (default) | **{t.hi(b + 'guided_ratio', ratio)}** | **{t.lo(b + 'guided_kept', pct)}** "
        f"| {t.lo(b + 'guided_same_id', pct)} | **{t.hi(b + 'guided_pos_rmse_m', length)}** |",
        f"| guided, map padded to 5,000 tags | {t.hi(b + 'guided_padded_ratio', ratio)} "
        f"| {t.lo(b + 'guided_padded_kept', pct)} | {t.lo(b + 'guided_padded_same_id', pct)} | |",
    ]
    return "\n".join(lines)


def block_sweep(figs, meta):
    """README "Any rig": the sweep of randomized worlds from sightings (world_sweep_test)."""
    t = Table(figs)

    def count(key):
        return str(int(round(t.get(key)[1])))

    def row(label, prefix):
        worst = " / ".join([t.hi(prefix + ".worst_pos_rmse_m", length), t.hi(prefix + ".worst_pos_max_m", length),
                            t.hi(prefix + ".worst_yaw_rmse_deg", deg)])
        cells = [label, count(prefix + ".worlds"), count(prefix + ".covered"), count(prefix + ".within_bounds"),
                 worst, t.hi(prefix + ".slowest_first_fix_s", lambda x: f"{x:.1f} s"),
                 count(prefix + ".ekf_worse_than_seed")]
        return "| " + " | ".join(cells) + " |"

    lines = [
        "| rigs (camera models) | worlds | covered | covered within the bounds "
        "| worst covered pos RMSE / max / yaw RMSE | slowest first fix (covered) | ekf worse than seed |",
        "|---|---|---|---|---|---|---|",
        row("worlds 1-24, as drawn", "sweep.all"),
    ]
    for group, label in [("plumb_bob", "plumb_bob only"), ("pinhole", "pinhole only"),
                         ("equidistant", "equidistant (fisheye) only"), ("mixed", "mixed models")]:
        if f"sweep.{group}.worlds" in figs:
            lines.append(row(f"worlds 1-24: {label}", f"sweep.{group}"))
    lines += [
        row("worlds 1-12, every camera a pinhole", "sweep_pinhole.all"),
        row("worlds 1-12, every camera a fisheye", "sweep_fisheye.all"),
    ]
    return "\n".join(lines)


BLOCKS = {"accuracy": block_accuracy, "performance": block_performance, "sweep": block_sweep}


def render_text(readme, figures, meta):
    out, pos = [], 0
    for m in BEGIN.finditer(readme):
        if m.start() < pos:
            continue
        end = readme.find(END, m.end())
        if end < 0:
            sys.exit(f"README: {m.group(0)} has no {END}")
        name = m.group(1)
        if name not in BLOCKS:
            sys.exit(f"README: unknown figure block {name} (known: {', '.join(BLOCKS)})")
        out.append(readme[pos:m.end()])
        out.append("\n" + BLOCKS[name](figures, meta) + "\n")
        pos = end
    out.append(readme[pos:])
    return "".join(out)


def main(argv):
    if len(argv) >= 3 and argv[1] == "aggregate":
        aggregate(argv[2], argv[3], argv[4:])
        return 0
    if len(argv) == 4 and argv[1] in ("render", "check"):
        readme_path, figures_path = argv[2], argv[3]
        figures, meta = read_figures(figures_path)
        with open(readme_path) as f:
            readme = f.read()
        try:
            new = render_text(readme, figures, meta)
        except KeyError as e:
            print(f"{readme_path}: {e.args[0]}", file=sys.stderr)
            return 1
        if argv[1] == "render":
            with open(readme_path, "w") as f:
                f.write(new)
            return 0
        if new != readme:
            sys.stdout.writelines(difflib.unified_diff(readme.splitlines(True), new.splitlines(True),
                                                       readme_path, "rendered from " + figures_path))
            print(f"{readme_path}: its figure tables differ from {figures_path}: "
                  "run scripts/benchmark (or scripts/lib/figures.py render)", file=sys.stderr)
            return 1
        print(f"{readme_path}: figure tables match {figures_path}")
        return 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
