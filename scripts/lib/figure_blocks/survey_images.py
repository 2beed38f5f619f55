"""README "Surveying the map": the localizer on the surveyed map against the true map, from rendered images
(long_survey_localize_images_test, producer survey_images: warehouse_survey surveyed with 3 anchors, its
first 150 s localized from images by the ekf with guided detection)."""
from figure_format import Table, length  # noqa: F401


def render(figs, meta):
    t = Table(figs)
    k = "survey_images.warehouse_survey."
    images = int(round(t.get(k + "images")[1]))
    cells = [
        f"warehouse_survey, 4 laps surveyed (3 anchors); its first 150 s localized from their {images:,} images",
        f"{t.hi(k + 'true_map.pos_rmse_m', length)} RMSE, {t.hi(k + 'true_map.pos_max_m', length)} max",
        f"{t.hi(k + 'surveyed_map.pos_rmse_m', length)} RMSE, {t.hi(k + 'surveyed_map.pos_max_m', length)} max",
        f"{t.hi(k + 'ratio', lambda x: f'{x:.2f}x')}",
        "met" if t.get(k + "ratio")[1] <= 1.3 else "NOT met",
    ]
    return "\n".join([
        "| drive (from images, ekf, guided detection) | on the true map | on the surveyed map | ratio "
        "| issue's goal (1.3x) |",
        "|---|---|---|---|---|",
        "| " + " | ".join(cells) + " |",
    ])
