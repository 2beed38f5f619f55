"""README "Calibrating the camera extrinsics": the intrinsics table (`--refine-intrinsics`). Producer
(scripts/benchmark, once): calibration_intrinsics (intrinsics_calibration_test: the test scene of
calibration_test_scene.h against its truth; euroc-stereo-grid and tagslam-stereo from
../shared/data against their factory intrinsics). Keys calibration_intrinsics.<row>.<what>; lengths
in m, angles in deg, intrinsics in px (k1 unitless), errors and changes absolute."""
from figure_format import Table, deg, length

P = "calibration_intrinsics."


def render(figs, meta):
    t = Table(figs)

    def v(key):
        return t.get(P + key)[1]

    def pct(x):
        return f"{x * 100:.0f} %"

    pf = "poor_factory."
    tg = "tagslam."
    refused = v("euroc.refused") > 0.5
    lines = [
        "| data | result |",
        "|---|---|",
        "| test scene (640x480 plumb_bob, left fixed, odometry), rig.yaml of right with f +2 %, centre +5 px, "
        f"k1 -0.08 -> -0.05 | without the flag right ends {length(v(pf + 'without_pos_m'))} / "
        f"{deg(v(pf + 'without_rot_deg'))} off the truth (RMS {v(pf + 'without_rms_px'):.2f} px); with it "
        f"{length(v(pf + 'with_pos_m'))} / {deg(v(pf + 'with_rot_deg'))} off (RMS {v(pf + 'with_rms_px'):.2f} px), "
        f"fx {v(pf + 'fx_error'):.2f} px off the truth 420 (std {v(pf + 'fx_std'):.2f}), cx "
        f"{v(pf + 'cx_error'):.2f} px off 319.5 (std {v(pf + 'cx_std'):.2f}), k1 {v(pf + 'k1_error'):.4f} off -0.08 "
        f"(std {v(pf + 'k1_std'):.4f}): every value within {v(pf + 'max_sigma'):.2f} sigma |",
        "| the same with the true intrinsics | the same solution: nothing moves by more than "
        f"{v('true_intrinsics.max_move_sigma'):.2f} sigma |",
        "| the same, corners only in a 320x240 window about the centre | refined with the coverage warning "
        f"({pct(v('centre_window.cell_fraction'))} of the cells), k2, p1, p2, k3 held, fx "
        f"{v('centre_window.fx_error'):.2f} px off (std {v('centre_window.fx_std'):.2f}) |",
        "| euroc-stereo-grid, cam1 (cam0 fixed) | "
        + (f"REFUSED: the tags stay in the image's left half ({v('euroc.min_half_fraction') * 100:.2f} % of the "
           "corners right of cx)" if refused else "NOT REFUSED (the test fails)")
        + f". Forced (the floor at 0 through the library, no bootstrap), cy moves "
        f"{v('euroc_forced.cy_change_px'):.1f} px ({v('euroc_forced.cy_change_sigma'):.0f} of its formal sigma) and "
        f"fx by {v('euroc_forced.fx_change_px_k3_held'):.1f} px with k3 held (by "
        f"{v('euroc_forced.fx_change_px_k3_free'):.2f} px with k3 free, as it is by default: the corners reach "
        f"the image's corners) |",
        f"| tagslam-stereo, cam1 (1280x1024 fisheye, cam0 fixed) | {pct(v(tg + 'cell_fraction'))} of the cells, "
        f"k3, k4 held (radius {pct(v(tg + 'radius_fraction'))}); from the factory values fx moves "
        f"{v(tg + 'fx_change_px'):.2f} px ({v(tg + 'fx_change_rel') * 100:.2f} %), fy {v(tg + 'fy_change_px'):.2f} px, "
        f"cx {v(tg + 'cx_change_px'):.2f} px, cy {v(tg + 'cy_change_px'):.2f} px; the two halves of the drive agree "
        f"to {v(tg + 'fx_halves_px'):.2f} px ({v(tg + 'fx_halves_rel') * 100:.2f} %) in fx but that is "
        f"{v(tg + 'fx_halves_sigma'):.0f} combined sigma: the intrinsics' std from one drive is too small on real "
        "data, as the extrinsics' formal std is |",
    ]
    return "\n".join(lines)
