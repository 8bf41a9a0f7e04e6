# SPDX-License-Identifier: Apache-2.0
if(FOLLOWD_SANITIZE)
  message(STATUS "followd: sanitizers ${FOLLOWD_SANITIZE}")
  add_compile_options(-fsanitize=${FOLLOWD_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${FOLLOWD_SANITIZE})
  if(FOLLOWD_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()
