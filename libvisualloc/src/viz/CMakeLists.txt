# viz (library visualloc_viz, linked by the rviz plugin): geometry and state for the 3-D views (rviz plugin); the displays only draw.
target_sources(visualloc_viz PRIVATE view_geometry.cc tag_sighting_memory.cc)
visualloc_add_test(view_geometry_test view_geometry_test.cc)
visualloc_add_test(tag_sighting_memory_test tag_sighting_memory_test.cc)
