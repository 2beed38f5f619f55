# core: conventions (transforms, quaternion order, tag frame, covariance order),
# errors, the domain types (TagId, Sighting, StampedPose).
target_sources(visualloc_core PRIVATE error.cc transform.cc tag_geometry.cc covariance.cc tag_id.cc)
visualloc_add_test(core_conventions_test conventions_test.cc)
visualloc_add_test(core_tag_id_test tag_id_test.cc)
