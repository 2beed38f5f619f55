"""README "Calibrating the camera extrinsics": the "Measured" table, the calibration on the real data
sets and on simulated drives against the simulator's truth. Producers (scripts/benchmark, once):
calibration_data (extrinsic_calibration_test: the real data, ../shared/data, and the wrong starts on
the test scene) and calibration_data_cli (calibrate_cli_test: `visualloc simulate` + `visualloc
calibrate`, and the swapped camera names). Keys calibration_data.<row>.<what>; lengths in m,
angles in deg, pixels in px."""
from figure_format import Table, deg, length

P = "calibration_data."


def px(x):
    """A pixel figure: 0.41 px, 16.8 px, 16,120 px."""
    if x >= 100:
        return f"{x:,.0f} px"
    return f"{x:.1f} px" if x >= 10 else f"{x:.2f} px"


def f1(x):
    return f"{x:.1f}"


def f4(x):
    return f"{x:.4f}"


def mm(x):
    return f"{x * 1000:.1f}"


def render(figs, meta):
    t = Table(figs)

    def hi(key, fmt):
        return t.hi(P + key, fmt)

    def cam(row, camera):
        """'0.41 mm / 0.004 deg' of a camera's position and rotation error."""
        return f"{hi(f'{row}.{camera}_pos_m', length)} / {hi(f'{row}.{camera}_rot_deg', deg)}"

    def stds(row, camera):
        return " / ".join(hi(f"{row}.{camera}_std_{a}_m", mm) for a in "xyz") + " mm"

    def real(key, name, reference):
        return (f"| {name} | cam1 within {hi(key + '.cam1_pos_m', length)} / {hi(key + '.cam1_rot_deg', deg)} "
                f"of {reference}; RMS {hi(key + '.rms_before_px', px)} -> {hi(key + '.rms_after_px', px)} |")

    uturn_std = " / ".join(
        f"{max(t.get(P + f'uturn_none_fixed.{c}_std_{a}_m')[1] for c in ('left', 'right')) * 1000:.1f}"
        for a in "xyz")
    loop_rot = max(t.get(P + f"loop_none_fixed.{c}_rot_deg")[1] for c in ("left", "right"))
    converged = int(round(t.get(P + "wrong_start.converged")[0]))
    checks = int(round(t.get(P + "swapped_names.checks_failed")[1]))
    lines = [
        "| data | result |",
        "|---|---|",
        real("tagslam", "tagslam-stereo (real, fisheye, hand-held, cam0 fixed)", "TagSLAM's solution"),
        real("euroc", "euroc-stereo-grid (real, cam0 fixed)", "the factory calibration"),
        f"| simulated warehouse_loop (3 laps), left fixed, odometry | right within {cam('loop_left_fixed', 'right')} |",
        f"| simulated, synchronised (8 laps), left fixed, no odometry | right within "
        f"{cam('sync_no_odometry', 'right')} |",
        f"| simulated warehouse_uturn (3 laps, 5 turns on the spot), none fixed, odometry | left within "
        f"{cam('uturn_none_fixed', 'left')}, right within {cam('uturn_none_fixed', 'right')} (reported std "
        f"{uturn_std} mm in x / y / z, the larger of the two cameras) |",
        f"| simulated warehouse_loop (3 laps, 90 deg arcs only), none fixed, odometry | left "
        f"{hi('loop_none_fixed.left_pos_m', length)}, right {hi('loop_none_fixed.right_pos_m', length)} off, "
        f"rotations within {deg(loop_rot)}: the arcs do not pin `base_link` sideways, and the tool says so "
        f"(reported std {hi('loop_none_fixed.left_std_y_m', mm)} / {hi('loop_none_fixed.right_std_y_m', mm)} mm "
        f"in y, and a warning to turn on the spot) |",
        f"| simulated, the issue's odometry (warehouse_loop, 2 laps, 10 Hz cameras, 1.5 % scale, 0.2 deg/m drift, "
        f"0.3 deg/sqrt(m) heading noise), true start, left fixed | right {cam('issue_odometry', 'right')} off "
        f"(std {stds('issue_odometry', 'right')}: within {hi('issue_odometry.right_max_sigma', f1)} "
        f"sigma), no error; heading noise estimated "
        f"{hi('issue_odometry.heading_rad_per_sqrt_m', f4)} rad/sqrt(m) (truth 0.0052; as given "
        f"0.0009: chi^2/dof {hi('issue_odometry.chi2_per_dof_as_given', f1)}). With a guess 10x too confident "
        f"(`--odom-sigma-rad-per-sqrt-m 0.0005 --odom-sigma-rad-per-sqrt-rad 0.0005`, chi^2/dof "
        f"{hi('issue_confident.chi2_per_dof_as_given', f1)}): estimated back to "
        f"{hi('issue_confident.heading_rad_per_sqrt_m', f4)} / {hi('issue_confident.heading_rad_per_sqrt_rad', f4)} "
        f"rad (truth 0.0052 / 0.0052), {hi('issue_confident.right_pos_m', length)} off; trusted "
        f"(`--fixed-odom-noise`): {hi('issue_trusted.right_pos_m', length)} off with std "
        f"{hi('issue_trusted.right_std_m', length)} ({hi('issue_trusted.right_max_sigma', f1)} sigma on the worst "
        f"axis), pixel noise estimate {hi('issue_trusted.pixel_sigma_px', px)} instead of "
        f"{hi('issue_odometry.pixel_sigma_px', px)} |",
        f"| the test scene with the issue's odometry, right started 20 cm / 10 deg off (3 directions) | "
        f"{'all three' if converged == 3 else f'{converged} of 3'} converge to the same solution, "
        f"{hi('wrong_start.worst_pos_m', length)} / {hi('wrong_start.worst_rot_deg', deg)} off |",
        f"| the issue's odometry, rig.yaml with the camera names swapped | error, exit 1, nothing written: RMS "
        f"{hi('swapped_names.rms_before_px', px)} with the rig given, and the solve diverges: "
        f"{checks} of the 3 checks fail (RMS after above before, corner noise above 3 px, right moved beyond "
        f"0.5 m; the diverged solution's own numbers are not bound) |",
    ]
    return "\n".join(lines)
