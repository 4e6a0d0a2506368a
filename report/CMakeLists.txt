# petune::report — the interactive report of a run directory (report.html:
# one self-contained page, docs/report.md), from the files the run wrote and
# its designs simulated again. Internal to the executable (not installed), no
# CLI11. The page's script and style are this folder's own (assets/),
# inlined at build time: no JavaScript library, nothing fetched.
set(PETUNE_REPORT_ASSETS ${CMAKE_CURRENT_SOURCE_DIR}/assets/report.js
                         ${CMAKE_CURRENT_SOURCE_DIR}/assets/report.css)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PETUNE_REPORT_ASSETS})
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/assets/report.js PETUNE_REPORT_SCRIPT)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/assets/report.css PETUNE_REPORT_STYLE)
foreach(text IN ITEMS PETUNE_REPORT_SCRIPT PETUNE_REPORT_STYLE)
  string(FIND "${${text}}" ")petune_asset\"" found)
  if(NOT found EQUAL -1)
    message(FATAL_ERROR "report/assets: the raw string's delimiter occurs in ${text}")
  endif()
endforeach()
configure_file(src/report_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp @ONLY)

add_library(petune_report STATIC
  src/report.cpp
  src/report_data.cpp
  src/report_designs.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
)
add_library(petune::report ALIAS petune_report)
target_include_directories(petune_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(petune_report PUBLIC petune::io petune::core nlohmann_json::nlohmann_json
                      PRIVATE petune_warnings)
