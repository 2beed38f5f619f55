"""README "Calibrating the camera extrinsics": the uncertainty table (formal, bootstrap and honest std
of cam1 on the real data sets, cam0 fixed, and the split-half check). Producers (scripts/benchmark,
once, both need ../shared/data): calibration_uncertainty_cli (calibrate_cli_test's real-data runs of
`visualloc calibrate --fix cam0`, no intrinsics_sigma) and calibration_uncertainty
(calibration_uncertainty_test, with intrinsics_sigma). Keys calibration_uncertainty.<row>.<what>;
lengths in m, angles in deg."""
from figure_format import Table

P = "calibration_uncertainty."


def render(figs, meta):
    t = Table(figs)

    def v(key):
        return t.get(P + key)[1]

    def mm3(row, what):
        return " / ".join(f"{v(f'{row}.{what}{a}_m') * 1000:.2f}" for a in "xyz") + " mm"

    def deg3(row, what):
        return " / ".join(f"{v(f'{row}.{what}{a}_deg'):.3f}" for a in ("rx", "ry", "rz")) + " deg"

    def split(row):
        passed = t.get(P + row + ".split_half_passed")[1] > 0.5 if P + row + ".split_half_passed" in figs else True
        s = v(row + ".split_half_sigma")
        return (f"split-half {s:.2f} sigma: passes" if passed
                else f"split-half {s:.1f} sigma apart: fails without `intrinsics_sigma`")

    lines = [
        "| data (cam1, `--fix cam0`) | formal std | bootstrap std (honest) | against the reference |",
        "|---|---|---|---|",
        f"| euroc-stereo-grid | {mm3('euroc', 'formal_std_')} | {mm3('euroc', 'std_')} | {split('euroc')} |",
        f"| tagslam-stereo | {mm3('tagslam', 'formal_std_')} | {mm3('tagslam', 'std_')} | {split('tagslam')} |",
        f"| euroc-stereo-grid, `intrinsics_sigma` 0.25 px (fx, fy, cx, cy), 1e-3 / 1e-4 (distortion) | | honest "
        f"{mm3('euroc_isigma', 'std_')}, {deg3('euroc_isigma', 'std_')} | factory calibration "
        f"{mm3('euroc_isigma', 'diff_')}, {deg3('euroc_isigma', 'diff_')} away: worst DOF "
        f"{v('euroc_isigma.worst_sigma'):.1f} sigma (the formal std does not cover it); {split('euroc_isigma')} |",
        f"| tagslam-stereo, the same `intrinsics_sigma` | | | {split('tagslam_isigma')} |",
    ]
    return "\n".join(lines)
