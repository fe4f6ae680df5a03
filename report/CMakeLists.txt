# ffd_report: the one writer of each report (docs/cli.md "Reports") — certificate, mass, warp, edit — as JSON and
# text. The `ffd` program prints them; the Python module (python/) returns the same objects as dicts.
add_library(ffd_report STATIC
  src/json.cpp
  src/certificate.cpp
  src/mass.cpp
  src/warp.cpp
  src/edit.cpp
)
target_include_directories(ffd_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffd_report PUBLIC ffd_solids nlohmann_json::nlohmann_json)
