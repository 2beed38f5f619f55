# io: the file formats of doc/formats.md (map.yaml, rig.yaml, the CSV files, a
# dataset folder), strict readers and atomic writers.
target_sources(visualloc_core PRIVATE
  atomic_file.cc
  text_format.cc
  strict_yaml.cc
  yaml_files.cc
  csv_reader.cc
  csv_files.cc
  dataset.cc
  image_file.cc)
visualloc_add_test(io_atomic_file_test atomic_file_test.cc)
visualloc_add_test(io_yaml_files_test yaml_files_test.cc)
visualloc_add_test(io_csv_files_test csv_files_test.cc)
visualloc_add_test(io_dataset_test dataset_test.cc)
# test/corpus: every bad input through the readers and the `visualloc` tool
# (run in child processes with a time limit).
visualloc_add_test(io_bad_input_corpus_test bad_input_corpus_test.cc)
if(TARGET io_bad_input_corpus_test)
  add_dependencies(io_bad_input_corpus_test visualloc)
endif()
# Bad images made at test time: the loader, the detector, the localizer, the tool.
visualloc_add_test(io_bad_image_test bad_image_test.cc)
if(TARGET io_bad_image_test)
  add_dependencies(io_bad_image_test visualloc)
endif()
