# petune::codegen — C code of a design: the constants header and the
# deployable C99 controller with its example program (docs/deploy.md).
# Needs only the model.
add_library(petune_codegen
  src/controller.cpp
  src/controller_header_text.cpp
  src/controller_runtime_text.cpp
  src/controller_example_text.cpp
  src/controller_units_text.cpp
  src/design_header.cpp
)
petune_unity(petune_codegen)
petune_room(codegen)
target_link_libraries(petune_codegen PUBLIC petune::core nlohmann_json::nlohmann_json
                      PRIVATE petune::io
                      $<BUILD_INTERFACE:petune_warnings>)
