# SPDX-License-Identifier: Apache-2.0
# Developer tools: followd-eval (tracker benchmark vs peers), simulator pieces.
foreach(dir eval sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
