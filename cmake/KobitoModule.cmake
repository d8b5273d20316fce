# kobito_module(<name> SOURCES ... [DETERMINISTIC])
# Declares the library kobito_<name> (alias kobito::<name>) with public headers in
# <name>/include and sources in <name>/src, as shared/DESIGN.md lays out.
# DETERMINISTIC adds -ffp-contract=off so results do not depend on FMA contraction.
function(kobito_module name)
  cmake_parse_arguments(ARG "DETERMINISTIC" "" "SOURCES" ${ARGN})
  add_library(kobito_${name} STATIC ${ARG_SOURCES})
  add_library(kobito::${name} ALIAS kobito_${name})
  target_include_directories(kobito_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  if(ARG_DETERMINISTIC)
    target_compile_options(kobito_${name} PRIVATE -ffp-contract=off)
  endif()
endfunction()
