# petune::io — the problem file: JSON <-> the model's plain structs, and
# parameter overrides by name (--set), result files, the outputs of runs read
# back (export, plot) and the value readers of spec files.
add_library(petune_io
  src/problem_parse.cpp
  src/problem_write.cpp
  src/json_file.cpp
  src/json_values.cpp
  src/overrides.cpp
  src/result_json.cpp
  src/parameters.cpp
  src/result_files.cpp
  src/files.cpp
  src/run_outputs.cpp
  src/spec_values.cpp
)
petune_unity(petune_io)
petune_room(io)
target_link_libraries(petune_io PUBLIC petune::core nlohmann_json::nlohmann_json
                      PRIVATE $<BUILD_INTERFACE:petune_warnings>)
