# camera: pinhole + plumb_bob / equidistant models, the rig.
target_sources(visualloc_core PRIVATE camera_model.cc rig.cc)
visualloc_add_test(camera_model_test camera_model_test.cc)
