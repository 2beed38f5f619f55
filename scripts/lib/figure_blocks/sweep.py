"""README "Any rig": the sweep of randomized worlds from sightings (world_sweep_test, once)."""
from figure_format import Table, deg, length, seconds  # noqa: F401


def render(figs, meta):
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
