# The README's figures, made by scripts/benchmark: do not edit by hand.
# Per figure the smallest and the largest value over the seeds below; the README
# tables are rendered from this file (scripts/lib/figures.py) and the tests
# check the code against it (libvisualloc/src/testing/figures.h).
seeds: 1, 2, 3
figures:
  bad_start.ekf.recovery_s: {min: 0.0556667, max: 0.0556667}
  bench.images90.d2_kept: {min: 0.0254372, max: 0.0342827}
  bench.images90.d2_pos_rmse_m: {min: 0.00573418, max: 0.00640989}
  bench.images90.d2_ratio: {min: 0.240962, max: 0.242634}
  bench.images90.d2_same_id: {min: 0.895634, max: 0.90514}
  bench.images90.full_pos_rmse_m: {min: 0.00549534, max: 0.00634719}
  bench.images90.guided_kept: {min: 0.988871, max: 0.989883}
  bench.images90.guided_padded_kept: {min: 0.988871, max: 0.989883}
  bench.images90.guided_padded_ratio: {min: 0.155012, max: 0.157251}
  bench.images90.guided_padded_same_id: {min: 0.99947, max: 1}
  bench.images90.guided_pos_rmse_m: {min: 0.00549594, max: 0.00634635}
  bench.images90.guided_ratio: {min: 0.156598, max: 0.158365}
  bench.images90.guided_same_id: {min: 0.99947, max: 1}
  false_positives.ekf.pos_max_m: {min: 0.0382817, max: 0.0414588}
  kidnapped.ekf.recovery_s: {min: 0.189, max: 0.189}
  loop90_images.ekf.nees: {min: 1.4585, max: 1.74377}
  loop90_images.ekf.pos_max_m: {min: 0.0269033, max: 0.0404364}
  loop90_images.ekf.pos_rmse_m: {min: 0.00549655, max: 0.00634706}
  loop90_images.ekf.yaw_rmse_deg: {min: 0.0375412, max: 0.0482995}
  loop90_images.seed.pos_max_m: {min: 0.667436, max: 0.796906}
  loop90_images.seed.pos_rmse_m: {min: 0.084883, max: 0.0968398}
  loop90_images.seed.yaw_rmse_deg: {min: 0.858224, max: 0.916414}
  loop_sightings.ekf.nees: {min: 1.86174, max: 2.10365}
  loop_sightings.ekf.pos_max_m: {min: 0.035035, max: 0.0407202}
  loop_sightings.ekf.pos_rmse_m: {min: 0.00572377, max: 0.00618926}
  loop_sightings.ekf.yaw_rmse_deg: {min: 0.0369319, max: 0.0440516}
  loop_sightings.odometry.pos_max_m: {min: 7.43628, max: 7.7198}
  loop_sightings.odometry.pos_rmse_m: {min: 3.09253, max: 3.55146}
  loop_sightings.odometry.yaw_rmse_deg: {min: 12.6804, max: 14.9824}
  loop_sightings.seed.pos_max_m: {min: 1.68386, max: 3.41933}
  loop_sightings.seed.pos_rmse_m: {min: 0.199131, max: 0.25062}
  loop_sightings.seed.yaw_rmse_deg: {min: 1.82973, max: 2.12316}
  sparse.ekf.largest_step_correction_m: {min: 0.0127769, max: 0.0132324}
  sparse.ekf.pos_max_m: {min: 0.387221, max: 0.613054}
  sparse.ekf.pos_rmse_m: {min: 0.110274, max: 0.144774}
  sparse.odometry.pos_max_m: {min: 7.43628, max: 7.7198}
