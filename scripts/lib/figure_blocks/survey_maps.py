"""README "Surveying the map": the built-in maps' drives surveyed against the simulator's truth, the
localizer on two of the surveyed maps, and the two real data sets against their reference layouts.
Producers (scripts/benchmark, once each; the tests fix simulation seed 1): survey_maps
(survey_localize_test: warehouse_survey 4 laps, sparse_survey 2 laps, warehouse_loop 6 laps, 3 anchors,
then the ekf on both maps), survey_maps_free (long_survey_random_world_test: warehouse_survey 4 laps
without anchors), survey_maps_short (survey_test: warehouse_loop 100 s, false_positives' update),
survey_maps_real (survey_real_data_test: ../shared/data)."""
from figure_format import Table, deg, length  # noqa: F401

GOAL_M, GOAL_DEG = 0.010, 0.5  # issue 16: every tag seen in >= 5 frames within 1 cm / 0.5 deg
GOAL_RATIO = 1.3               # issue 16: the localizer on the surveyed map within 1.3x of the true map's


def render(figs, meta):
    t = Table(figs)

    def count(key):
        return int(round(t.get(key)[1]))

    def ratio(x):
        return f"{x:.2f}x"

    def errors(k, rms=True):
        """tags, max error, RMS, tags beyond 3 sigma; and whether the issue's goal is met."""
        pos, rot = t.get(k + "max_pos_m")[1], t.get(k + "max_rot_deg")[1]
        beyond = count(k + "beyond_3_sigma")
        text = f"{count(k + 'tags')} tags, max {length(pos)} / {deg(rot)}"
        if rms:
            text += f", RMS {t.hi(k + 'rms_pos_m', length)}"
        text += ", none beyond 3 sigma" if beyond == 0 else f", {beyond} beyond 3 sigma"
        met = pos <= GOAL_M and rot <= GOAL_DEG and beyond == 0
        return text, "met" if met else "NOT met"

    def sightings(k):
        total, used = count(k + "sightings"), count(k + "sightings_used")
        return f"{total:,} sightings, {'all' if used == total else f'{used:,}'} used"

    rows = []
    k = "survey_maps.warehouse_survey_4."
    rows.append((f"warehouse_survey, 4 laps, 3 anchors ({sightings(k)}; `survey_localize_test`)",) + errors(k))
    rows.append(("warehouse_survey, 4 laps, no anchor, aligned onto the truth by a rigid fit (`long_survey_random_world_test`)",)
                + errors(k + "free.", rms=False))
    k = "survey_maps.sparse_survey_2."
    rows.append((f"sparse_survey, 2 laps, 3 anchors ({sightings(k)}; `survey_localize_test`)",) + errors(k))
    k = "survey_maps.warehouse_loop_6."
    rows.append((f"warehouse_loop (the demo drive), 6 laps, 3 anchors ({sightings(k)}; `survey_localize_test`)",)
                + errors(k))
    rows.append(("warehouse_loop, 100 s (one lap), 3 anchors (`survey_test`)",)
                + errors("survey_maps.warehouse_loop_100s.anchors.", rms=False))
    rows.append(("warehouse_loop, 100 s, no anchor, aligned by the true first pose (`survey_test`)",)
                + errors("survey_maps.warehouse_loop_100s.free.", rms=False))
    k = "survey_maps.false_positives."
    moved, spurious, changed = count(k + "moved"), count(k + "spurious_placed"), count(k + "not_kept")
    update = (f"{'exactly one tag' if moved == 1 else f'{moved} tags'} flagged as moved: tag "
              f"{count(k + 'moved_id')} (by {t.hi(k + 'displacement_m', length)}); {spurious} spurious ids placed; "
              f"{count(k + 'kept')} other tags kept as they were, {changed} changed")
    rows.append(("false_positives, 100 s, `--map` = its stale map (tag 3 moved 1 m; `survey_test`)", update, "-"))
    for key, name, ref in [("euroc", "euroc-stereo-grid", "the grid's layout"),
                           ("tagslam", "tagslam-stereo", "TagSLAM's tag poses")]:
        k = f"survey_maps.{key}."
        rows.append((f"{name} (real, hand-held, no odometry, no anchor; `survey_real_data_test`) against {ref}, "
                     "after a rigid fit",
                     f"{count(k + 'tags')} tags, RMS {t.hi(k + 'rms_pos_m', length)}, max "
                     f"{t.hi(k + 'max_pos_m', length)} / {t.hi(k + 'max_rot_deg', deg)}", "-"))
    lines = ["| data | result (tags seen in >= 5 frames, against the truth) | issue's goal (1 cm / 0.5 deg) |",
             "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]

    lines += ["", "| drive surveyed, then localized from its sightings (ekf; `survey_localize_test`) "
              "| on the true map | on the surveyed map | ratio | issue's goal (1.3x) |", "|---|---|---|---|---|"]
    for key, name in [("warehouse_survey_4", "warehouse_survey, 4 laps"),
                      ("warehouse_loop_6", "warehouse_loop, 6 laps")]:
        k = f"survey_maps.{key}.localize."
        r = t.get(k + "ratio")[1]
        lines.append(f"| {name} | {t.hi(k + 'true_map.pos_rmse_m', length)} RMSE "
                     f"| {t.hi(k + 'surveyed_map.pos_rmse_m', length)} RMSE | {t.hi(k + 'ratio', ratio)} "
                     f"| {'met' if r <= GOAL_RATIO else 'NOT met'} |")
    return "\n".join(lines)
