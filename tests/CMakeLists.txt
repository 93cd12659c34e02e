# Tests mirror the source tree: tests/<part>/<stage>/ holds the tests of <part>/<stage>/.
add_subdirectory(support)
add_subdirectory(protocol)
add_subdirectory(shared)
add_subdirectory(target)
if(NOT IMP_TARGET_ONLY)
  add_subdirectory(host)
  add_subdirectory(tools)
endif()
