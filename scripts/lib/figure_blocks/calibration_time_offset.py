"""README "Calibrating the camera extrinsics": camera time offsets estimated in simulation
(warehouse_loop, +25 ms on left and -15 ms on right injected). Producer (scripts/benchmark, once):
calibration_time_offset (calibration_time_offset_test). Keys calibration_time_offset.<what>: offset
errors and sigmas in ms, RMSE in m."""
from figure_format import Table, length

P = "calibration_time_offset."


def render(figs, meta):
    t = Table(figs)

    def ms(key):
        return f"{t.get(P + key)[1]:.2f}"

    def rmse(key):
        return t.hi(P + key, length)

    return (f"Injected +25 / -15 ms come back within {ms('left_error_ms')} / {ms('right_error_ms')} ms "
            f"(sigma {ms('left_sigma_ms')} / {ms('right_sigma_ms')} ms), and the localizer (ekf, from the "
            f"sightings) is as accurate with the estimated offsets as with the true ones "
            f"({rmse('localizer_estimated_pos_rmse_m')} / {rmse('localizer_true_pos_rmse_m')} position RMSE; "
            f"{rmse('localizer_ignored_pos_rmse_m')} ignoring them).")
