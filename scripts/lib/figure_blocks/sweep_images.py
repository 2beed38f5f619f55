"""The sweep of randomized worlds from rendered images (world_sweep_images_test, once).

README "Any rig" (no scope): the worlds every CI run checks (the test's kCiWorlds). doc/sweeps.md
(scope "sweep"): worlds 1-6 and their summary, checked when the sweep runs
(scripts/benchmark --only sweep_images, or VISUALLOC_SWEEP_IMAGES_ALL=1)."""
from figure_format import Table, deg, length

CI_WORLDS = (3, 6)  # world_sweep_images_test.cc kCiWorlds


def render(figs, meta, scope=None):
    t = Table(figs)

    def count(key):
        return int(round(t.get(key)[1]))

    worlds = sorted({int(k.split(".")[1][len("world_"):]) for k in figs if k.startswith("sweep_images.world_")})
    lines = [
        "| world | rig | tags | covered | ekf pos RMSE / max / yaw RMSE | first fix | seed pos RMSE (same span) |",
        "|---|---|---|---|---|---|---|",
    ]
    for w in worlds:
        if scope != "sweep" and w not in CI_WORLDS:
            continue
        k = f"sweep_images.world_{w}."
        models = [m for m in ("pinhole", "plumb_bob", "equidistant") if count(k + "has_" + m)]
        n = count(k + "cameras")
        rig = f"{n} camera{'s' if n > 1 else ''}: {', '.join(models)}"
        cover = t.get(k + "coverage")[0]
        covered = f"{100 * cover:.0f} % ({'yes' if cover >= 0.7 else 'no'})"
        if count(k + "ekf_ok"):
            ekf = " / ".join([t.hi(k + "pos_rmse_m", length), t.hi(k + "pos_max_m", length),
                              t.hi(k + "yaw_rmse_deg", deg)])
            fix = t.hi(k + "first_fix_s", lambda x: f"{x:.1f} s")
        else:
            ekf, fix = "no fix", "-"
        seed = t.hi(k + "seed_pos_rmse_m", length) if k + "seed_pos_rmse_m" in figs else "-"
        lines.append("| " + " | ".join([str(w), rig, t.hi(k + "tag_size_m", lambda x: f"{x:.2f} m"), covered, ekf,
                                        fix, seed]) + " |")
    if scope != "sweep":
        return "\n".join(lines)
    a = "sweep_images.all."
    summary = (f"{count(a + 'covered')} of {count(a + 'worlds')} covered, {count(a + 'within_bounds')} within the bounds; "
               f"ekf worse than seed: {count(a + 'ekf_worse_than_seed')}")
    worst = " / ".join([t.hi(a + "worst_pos_rmse_m", length), t.hi(a + "worst_pos_max_m", length),
                        t.hi(a + "worst_yaw_rmse_deg", deg)])
    lines.append(f"| worlds {worlds[0]}-{worlds[-1]} | {summary} | | | worst covered: {worst} "
                 f"| slowest covered: {t.hi(a + 'slowest_first_fix_s', lambda x: f'{x:.1f} s')} | |")
    return "\n".join(lines)
