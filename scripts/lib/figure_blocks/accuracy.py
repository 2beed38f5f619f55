"""README "What it achieves": accuracy per scenario and input (cli_localize_test, per seed)."""
from figure_format import Table, deg, length, seconds  # noqa: F401


def render(figs, meta):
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
