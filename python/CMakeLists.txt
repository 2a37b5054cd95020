# The Python package sift (docs/python.md): the compiled extension sift._sift, which links the same
# libraries as the command line, beside the pure-Python package python/sift/. The build tree holds a
# usable package: build/python/sift/ gets the .py files (copied at build time) and the extension, so that
# PYTHONPATH=build/python works without an install; `cmake --install build --component python` puts the
# same files into Debian's python3 site directory.
pybind11_add_module(sift_python MODULE src/module.cpp)
set_target_properties(sift_python PROPERTIES OUTPUT_NAME _sift LIBRARY_OUTPUT_DIRECTORY
                                             ${CMAKE_CURRENT_BINARY_DIR}/sift)
target_link_libraries(sift_python PRIVATE sift_workflows sift_report sift_calibration sift_models sift_dem
                                          sift_io sift_stats sift_core nlohmann_json::nlohmann_json)
# Where the package finds the `sift` executable for the child runs of study, explore and optimize, and
# for passage: the built binary, unless SIFT_EXECUTABLE says otherwise at run time (sift/__init__.py). An
# installed package points at the installed binary instead (configured below into _paths.py).
file(GLOB sift_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sift/*.py)
set(sift_build_paths ${CMAKE_CURRENT_BINARY_DIR}/sift/_paths.py)
file(GENERATE OUTPUT ${sift_build_paths}
     CONTENT "# Written by CMake (python/CMakeLists.txt): the build tree's sift binary.\nSIFT_EXECUTABLE = \"$<TARGET_FILE:sift>\"\n")
add_custom_target(sift_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${sift_python_sources} ${CMAKE_CURRENT_BINARY_DIR}/sift/
  DEPENDS ${sift_python_sources}
  COMMENT "Copying the sift Python package into the build tree")
add_dependencies(sift_python sift_python_files sift)

# Installation: Debian's python3 reads PREFIX/lib/python3.X/dist-packages (/usr/local by default). A
# relative SIFT_PYTHON_INSTALL_DIR is under the prefix, so that `cmake --install BUILD --prefix P` moves it.
set(SIFT_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages
    CACHE PATH "Where `cmake --install BUILD --component python` puts the package (relative: under the prefix)")
install(TARGETS sift_python LIBRARY DESTINATION ${SIFT_PYTHON_INSTALL_DIR}/sift COMPONENT python)
install(FILES ${sift_python_sources} DESTINATION ${SIFT_PYTHON_INSTALL_DIR}/sift COMPONENT python)
# The package's own sift binary goes with it (the workflows' runs are its children).
install(TARGETS sift RUNTIME DESTINATION bin COMPONENT python)
# The installed package names the installed binary: the prefix is known only at install time (--prefix).
install(CODE "
  set(dir \"${SIFT_PYTHON_INSTALL_DIR}\")
  if(NOT IS_ABSOLUTE \"\${dir}\")
    set(dir \"\${CMAKE_INSTALL_PREFIX}/\${dir}\")
  endif()
  file(WRITE \"\$ENV{DESTDIR}\${dir}/sift/_paths.py\"
       \"# Written by cmake --install (python/CMakeLists.txt): the installed sift binary.\\nSIFT_EXECUTABLE = \\\"\${CMAKE_INSTALL_PREFIX}/bin/$<TARGET_FILE_NAME:sift>\\\"\\n\")
  message(STATUS \"Installing: \${dir}/sift/_paths.py\")
" COMPONENT python)
