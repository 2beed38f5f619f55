"""README "Performance": guided against whole-frame detection (cli_localize_test, per seed)."""
from figure_format import Table, deg, length, seconds  # noqa: F401


def render(figs, meta):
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
