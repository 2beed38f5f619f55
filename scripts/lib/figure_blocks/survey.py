"""Random worlds 1-8 driven as a survey (long_survey_random_world_test, once: simulation seed 3).

README "Surveying the map" (no scope): the cells every CI run checks, CI_CELLS (the test's
World1HasNoTagInItsWrongPlanarPose and World4MeetsTheGoalWithAndWithoutAnchors). doc/sweeps.md
(scope "sweep"): worlds 1-8 and the count of those meeting the goal (its SweepWorlds1To8, checked
when the sweep runs: scripts/benchmark --only survey)."""
from figure_format import Table, deg, length  # noqa: F401

GOAL_M, GOAL_DEG = 0.010, 0.5  # issue 16: every tag seen in >= 5 frames within 1 cm / 0.5 deg and 3 sigma
CI_CELLS = {1: ("anchors",), 4: ("anchors", "free")}
NOT_IN_CI = "sweep only (doc/sweeps.md)"


def render(figs, meta, scope=None):
    t = Table(figs)

    def count(key):
        return int(round(t.get(key)[1]))

    def cell(prefix):
        pos, rot = t.get(prefix + ".max_pos_m")[1], t.get(prefix + ".max_rot_deg")[1]
        beyond, missing = count(prefix + ".beyond_3_sigma"), count(prefix + ".not_placed")
        diverged, ambiguous = count(prefix + ".diverged"), count(prefix + ".ambiguous")
        met = pos <= GOAL_M and rot <= GOAL_DEG and beyond == 0 and missing == 0 and not diverged
        if diverged:
            return f"diverged (warning \"did not converge\"), {beyond} beyond 3 sigma", met
        text = f"{length(pos)} / {deg(rot)}, {beyond} beyond 3 sigma"
        if missing:
            text += f", {missing} not placed"
        if ambiguous:
            text += f", {ambiguous} ambiguous"
        return text, met

    lines = [
        "| world (survey drive, 2 laps) | 3 anchors: max error, tags beyond 3 sigma (and reported ambiguous) "
        "| no anchor, aligned | "
        "issue's goal (1 cm / 0.5 deg, 3 sigma) |",
        "|---|---|---|---|",
    ]
    worlds = 0
    while f"survey.w{worlds + 1}.anchors.max_pos_m" in figs:
        worlds += 1
    for w in range(1, worlds + 1):
        cells = ("anchors", "free") if scope == "sweep" else CI_CELLS.get(w, ())
        if not cells:
            continue
        a, a_met = cell(f"survey.w{w}.anchors") if "anchors" in cells else (NOT_IN_CI, None)
        f, f_met = cell(f"survey.w{w}.free") if "free" in cells else (NOT_IN_CI, None)
        if f_met is None:
            goal = "met with anchors" if a_met else "NOT met with anchors"
        else:
            goal = "met" if a_met and f_met else ("met with anchors only" if a_met else
                                                  ("met without anchors only" if f_met else "NOT met"))
        lines.append(f"| world {w} | {a} | {f} | {goal} |")
    if scope != "sweep":
        return "\n".join(lines)
    lines.append(f"| worlds meeting the goal | {count('survey.sweep.anchors.met')} of {count('survey.sweep.worlds')} "
                 f"({count('survey.sweep.anchors.within_3_sigma')} with every tag placed and within 3 sigma) "
                 f"| {count('survey.sweep.free.met')} of {count('survey.sweep.worlds')} "
                 f"({count('survey.sweep.free.within_3_sigma')} within 3 sigma) "
                 f"| {count('survey.sweep.anchors.diverged')} / {count('survey.sweep.free.diverged')} did not converge |")
    return "\n".join(lines)
