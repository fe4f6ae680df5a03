# End-to-end tests of the ffd program on the malformed-input corpus (tests/data/bad): they run build/bin/ffd.
# OpenVDB writes the level-set cases of the wrong kind at test time.
ffd_add_test(ffd_test_bad_input
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/bad_input_test.cpp
  LIBS OpenVDB::openvdb nlohmann_json::nlohmann_json)
add_dependencies(ffd_test_bad_input ffd)
