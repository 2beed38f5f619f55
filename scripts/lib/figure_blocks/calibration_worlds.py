"""The calibration on randomized worlds driven as a calibration drive (random_world_calibration_test, once).

README "Calibrating the camera extrinsics" (no scope): worlds 1-8, what every CI run checks
(producer calibration_worlds). doc/sweeps.md (scope "sweep"): the 24-world sweep, checked when it
runs (producer calibration_sweep: scripts/benchmark --only calibration_sweep)."""
from figure_format import Table, deg, length  # noqa: F401

GROUPS = [("all", "all rigs"), ("plumb_bob", "plumb_bob only"), ("pinhole", "pinhole only"),
          ("equidistant", "equidistant (fisheye) only"), ("mixed", "mixed models")]


def render(figs, meta, scope=None):
    t = Table(figs)

    def count(key):
        return str(int(round(t.get(key)[1])))

    def row(label, prefix):
        observed = count(prefix + ".observed")
        worst = " / ".join([t.hi(prefix + ".worst_pos_m", length), t.hi(prefix + ".worst_rot_deg", deg),
                            t.hi(prefix + ".worst_sigma", lambda x: f"{x:.2f} sigma")])
        wrong = f"{count(prefix + '.wrong_start_same')} same, {count(prefix + '.wrong_start_stopped')} stopped"
        cells = [label, count(prefix + ".worlds"), count(prefix + ".cameras"), observed,
                 f"{count(prefix + '.within_bar')} of {observed}", f"{count(prefix + '.within_sigma')} of {observed}",
                 worst, count(prefix + ".not_observable"), count(prefix + ".stopped"), wrong]
        return "| " + " | ".join(cells) + " |"

    lines = [
        "| worlds (rigs by camera model) | worlds | camera results | observed | within 3 mm / 0.1 deg "
        "| within 3 sigma | worst error / rotation / sigma | not observable (reported) | runs stopped "
        "| start 20 cm / 10 deg off |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    spans = [("calibration_worlds.sweep", "worlds 1-24")] if scope == "sweep" else [("calibration_worlds.ci", "worlds 1-8")]
    for prefix, span in spans:
        for group, label in GROUPS:
            if f"{prefix}.{group}.worlds" in figs:
                lines.append(row(f"{span}: {label}", f"{prefix}.{group}"))
    return "\n".join(lines)
