# petune::petune — the umbrella: petune/petune.hpp and every library it
# names, for users who want the whole API with one include and one target
# (docs/library.md). An interface target of its own, so that petune::tuning
# links neither Ipopt nor the code generators. Built with the tuning wing.
add_library(petune_api INTERFACE)
add_library(petune::petune ALIAS petune_api)
target_include_directories(petune_api INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(petune_api PROPERTIES EXPORT_NAME petune)
target_link_libraries(petune_api INTERFACE petune::tuning petune::design petune::codegen)
