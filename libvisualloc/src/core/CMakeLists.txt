# core: conventions (transforms, quaternion order, tag frame, covariance order), errors.
target_sources(visualloc_core PRIVATE error.cc transform.cc tag_geometry.cc covariance.cc)
visualloc_add_test(core_conventions_test conventions_test.cc)
