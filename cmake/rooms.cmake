# petune_room(NAME): what every room's CMakeLists.txt would otherwise repeat
# for its library petune_NAME (already added with its sources): the alias
# petune::NAME, its public headers (NAME/include/petune/NAME/, installed under
# the prefix's include/) and its name in the exported package.
function(petune_room name)
  add_library(petune::${name} ALIAS petune_${name})
  target_include_directories(petune_${name} PUBLIC
                             $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(petune_${name} PROPERTIES EXPORT_NAME ${name})
endfunction()
