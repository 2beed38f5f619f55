# The README's figures, made by scripts/benchmark: do not edit by hand.
# Per figure the smallest and the largest value over the seeds below; the README
# tables are rendered from this file (scripts/lib/figures.py) and the tests
# check the code against it (libvisualloc/src/testing/figures.h).
seeds: 1, 2, 3
figures:
  bad_start.ekf.recovery_s: {min: 0.0556667, max: 0.0556667}
  bench.images90.d2_kept: {min: 0.0254372, max: 0.0342827}
  bench.images90.d2_pos_rmse_m: {min: 0.0069857, max: 0.00798901}
  bench.images90.d2_ratio: {min: 0.242888, max: 0.244697}
  bench.images90.d2_same_id: {min: 0.895634, max: 0.90514}
  bench.images90.full_pos_rmse_m: {min: 0.0068284, max: 0.00784689}
  bench.images90.guided_kept: {min: 0.989401, max: 0.991034}
  bench.images90.guided_padded_kept: {min: 0.989401, max: 0.991034}
  bench.images90.guided_padded_ratio: {min: 0.155184, max: 0.159781}
  bench.images90.guided_padded_same_id: {min: 0.99947, max: 1}
  bench.images90.guided_pos_rmse_m: {min: 0.00679468, max: 0.00784043}
  bench.images90.guided_ratio: {min: 0.156051, max: 0.16175}
  bench.images90.guided_same_id: {min: 0.99947, max: 1}
  false_positives.ekf.pos_max_m: {min: 0.0346883, max: 0.040955}
  kidnapped.ekf.recovery_s: {min: 0.189, max: 0.189}
  loop90_images.ekf.nees: {min: 1.79487, max: 2.1446}
  loop90_images.ekf.pos_max_m: {min: 0.0283269, max: 0.0399151}
  loop90_images.ekf.pos_rmse_m: {min: 0.00679544, max: 0.0078413}
  loop90_images.ekf.yaw_rmse_deg: {min: 0.0504463, max: 0.0622794}
  loop90_images.seed.pos_max_m: {min: 0.667436, max: 0.796906}
  loop90_images.seed.pos_rmse_m: {min: 0.0849011, max: 0.0968493}
  loop90_images.seed.yaw_rmse_deg: {min: 0.858627, max: 0.917087}
  loop_sightings.ekf.nees: {min: 2.60372, max: 2.74504}
  loop_sightings.ekf.pos_max_m: {min: 0.0350604, max: 0.0415936}
  loop_sightings.ekf.pos_rmse_m: {min: 0.00821833, max: 0.00872365}
  loop_sightings.ekf.yaw_rmse_deg: {min: 0.0513044, max: 0.060142}
  loop_sightings.odometry.pos_max_m: {min: 7.43628, max: 7.7198}
  loop_sightings.odometry.pos_rmse_m: {min: 3.09253, max: 3.55146}
  loop_sightings.odometry.yaw_rmse_deg: {min: 12.6804, max: 14.9824}
  loop_sightings.seed.pos_max_m: {min: 1.68386, max: 3.41933}
  loop_sightings.seed.pos_rmse_m: {min: 0.199131, max: 0.25062}
  loop_sightings.seed.yaw_rmse_deg: {min: 1.82973, max: 2.12316}
  sparse.ekf.largest_step_correction_m: {min: 0.0136081, max: 0.0139247}
  sparse.ekf.pos_max_m: {min: 0.387221, max: 0.613054}
  sparse.ekf.pos_rmse_m: {min: 0.104135, max: 0.140692}
  sparse.odometry.pos_max_m: {min: 7.43628, max: 7.7198}
