# The library's layers, bottom to top. Each layer is a static library that
# links only the layers below it and sees only their headers: its include
# root, ${PROJECT_BINARY_DIR}/layers/<layer>, holds symbolic links to the
# header folders of its own layer and of the layers below, and nothing else.
# An #include that points up a layer therefore fails to compile, in the
# layer's sources and in its headers alike (tests/layering/ proves it).
# docs/architecture.md draws the diagram.
#
#   keepout_layer(NAME
#     HEADERS <entries of include/keepout/ that belong to this layer>
#     SOURCES <files> [BELOW <layer below>] [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
#
# The target is keepout_<NAME>, exported as keepout::<NAME>.

set(KEEPOUT_LAYERS "")

function(keepout_layer name)
  cmake_parse_arguments(L "" "BELOW" "HEADERS;SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(entries ${L_HEADERS})
  if(L_BELOW)
    get_property(below GLOBAL PROPERTY KEEPOUT_LAYER_ENTRIES_${L_BELOW})
    list(APPEND entries ${below})
  endif()
  set_property(GLOBAL PROPERTY KEEPOUT_LAYER_ENTRIES_${name} ${entries})
  set_property(GLOBAL PROPERTY KEEPOUT_LAYER_OWN_${name} ${L_HEADERS})
  list(TRANSFORM L_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE sources)
  set_property(GLOBAL PROPERTY KEEPOUT_LAYER_SOURCES_${name} ${sources})  # the flight build's (tests/CMakeLists.txt)

  set(root ${PROJECT_BINARY_DIR}/layers/${name})
  file(REMOVE_RECURSE ${root})
  file(MAKE_DIRECTORY ${root}/keepout)
  foreach(e ${entries})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/keepout/${e} ${root}/keepout/${e} SYMBOLIC)
  endforeach()

  add_library(keepout_${name} STATIC ${L_SOURCES})
  add_library(keepout::${name} ALIAS keepout_${name})
  set_target_properties(keepout_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(keepout_${name} PUBLIC
    $<BUILD_INTERFACE:${root}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(L_BELOW)
    target_link_libraries(keepout_${name} PUBLIC keepout_${L_BELOW})
  endif()
  target_link_libraries(keepout_${name} PUBLIC ${L_PUBLIC_LIBS} PRIVATE ${L_PRIVATE_LIBS})
  keepout_warnings(keepout_${name})

  set(layers ${KEEPOUT_LAYERS})
  list(APPEND layers ${name})
  set(KEEPOUT_LAYERS ${layers} PARENT_SCOPE)
endfunction()
