# One GoogleTest executable per test file; each area's folder lists its own.
include(GoogleTest)

# sift_add_test(NAME SOURCE LIBS... [LABELS label...])
function(sift_add_test name source)
  cmake_parse_arguments(T "" "" "LIBS;LABELS" ${ARGN})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${source})
    message(FATAL_ERROR "test ${name}: missing source ${source}")
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  # Passive OpenMP waits: ctest runs tests side by side on few cores, where spinning threads starve.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "OMP_WAIT_POLICY=passive")
endfunction()

foreach(area core stats io dem models calibration report e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
