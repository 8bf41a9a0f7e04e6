# SPDX-License-Identifier: Apache-2.0
# One interface target carries the project's warning set; every followd target
# links it privately so third-party headers are not affected.
add_library(followd_warnings INTERFACE)
add_library(followd::warnings ALIAS followd_warnings)
target_compile_options(followd_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wnull-dereference)
if(FOLLOWD_WERROR)
  target_compile_options(followd_warnings INTERFACE -Werror)
endif()

# followd_module(NAME SOURCES...) : a library target followd_NAME with the
# alias followd::NAME, the warnings applied and src/ on the include path.
function(followd_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS;INCLUDES" ${ARGN})
  add_library(followd_${name} ${ARG_SOURCES})
  add_library(followd::${name} ALIAS followd_${name})
  target_include_directories(followd_${name} PUBLIC ${ARG_INCLUDES})
  target_link_libraries(followd_${name} PUBLIC ${ARG_PUBLIC_LIBS}
                        PRIVATE followd::warnings ${ARG_PRIVATE_LIBS})
  set_target_properties(followd_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# followd_executable(NAME SOURCES... LIBS ...) : an executable in <build>/bin.
function(followd_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE followd::warnings ${ARG_LIBS})
endfunction()

# Adds every immediate subdirectory of the current source dir that has a
# CMakeLists.txt, so each module's tests and tools live in their own folder.
function(followd_add_subdirs)
  file(GLOB children LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
  foreach(child ${children})
    if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
