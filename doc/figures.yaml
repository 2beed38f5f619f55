# The README's figures, made by scripts/benchmark: do not edit by hand.
# Per figure the smallest and the largest value over the seeds below; the README
# tables are rendered from this file (scripts/lib/figures.py) and the tests
# check the code against it (libvisualloc/src/testing/figures.h).
seeds: 1, 2, 3
figures:
  bad_start.ekf.recovery_s: {min: 0.0556667, max: 0.0556667}
  bench.images90.d2_kept: {min: 0.0254372, max: 0.0342827}
  bench.images90.d2_pos_rmse_m: {min: 0.00520817, max: 0.00633775}
  bench.images90.d2_ratio: {min: 0.241612, max: 0.243071}
  bench.images90.d2_same_id: {min: 0.895634, max: 0.90514}
  bench.images90.full_pos_rmse_m: {min: 0.00494, max: 0.00626257}
  bench.images90.guided_kept: {min: 0.988871, max: 0.989883}
  bench.images90.guided_padded_kept: {min: 0.988871, max: 0.989883}
  bench.images90.guided_padded_ratio: {min: 0.148299, max: 0.157171}
  bench.images90.guided_padded_same_id: {min: 0.99947, max: 1}
  bench.images90.guided_pos_rmse_m: {min: 0.00494068, max: 0.00626167}
  bench.images90.guided_ratio: {min: 0.149619, max: 0.158679}
  bench.images90.guided_same_id: {min: 0.99947, max: 1}
  false_positives.ekf.pos_max_m: {min: 0.0382759, max: 0.0436254}
  kidnapped.ekf.recovery_s: {min: 0.189, max: 0.189}
  loop90_images.ekf.nees: {min: 1.55261, max: 1.83768}
  loop90_images.ekf.pos_max_m: {min: 0.0225975, max: 0.0419541}
  loop90_images.ekf.pos_rmse_m: {min: 0.00494068, max: 0.00626167}
  loop90_images.ekf.yaw_rmse_deg: {min: 0.0370714, max: 0.0492951}
  loop90_images.seed.pos_max_m: {min: 0.667436, max: 0.796906}
  loop90_images.seed.pos_rmse_m: {min: 0.084883, max: 0.0968398}
  loop90_images.seed.yaw_rmse_deg: {min: 0.858224, max: 0.916414}
  loop_sightings.ekf.nees: {min: 1.89995, max: 2.16011}
  loop_sightings.ekf.pos_max_m: {min: 0.0350545, max: 0.0426577}
  loop_sightings.ekf.pos_rmse_m: {min: 0.0055426, max: 0.00616663}
  loop_sightings.ekf.yaw_rmse_deg: {min: 0.036717, max: 0.0445501}
  loop_sightings.odometry.pos_max_m: {min: 7.43628, max: 7.7198}
  loop_sightings.odometry.pos_rmse_m: {min: 3.09253, max: 3.55146}
  loop_sightings.odometry.yaw_rmse_deg: {min: 12.6804, max: 14.9824}
  loop_sightings.seed.pos_max_m: {min: 1.68386, max: 3.41933}
  loop_sightings.seed.pos_rmse_m: {min: 0.199131, max: 0.25062}
  loop_sightings.seed.yaw_rmse_deg: {min: 1.82973, max: 2.12316}
  sparse.ekf.largest_step_correction_m: {min: 0.0127769, max: 0.0132584}
  sparse.ekf.pos_max_m: {min: 0.30914, max: 0.373693}
  sparse.ekf.pos_rmse_m: {min: 0.0865068, max: 0.102715}
  sparse.odometry.pos_max_m: {min: 7.43628, max: 7.7198}
