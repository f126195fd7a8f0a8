find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# One test binary; every TEST is discovered and run by ctest individually.
file(GLOB_RECURSE _test_src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(relray_tests ${_test_src})
target_include_directories(relray_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
# The tests read images back with OpenImageIO, OpenColorIO and OpenEXR directly (not through relray's
# io), and link the image plugin, which io then uses without dlopen(), and the command-line library
# (tests/cli: its text formatting, tested without running the CLI).
target_link_libraries(relray_tests PRIVATE relray_engine relray_geometry embree
  OpenImageIO::OpenImageIO PkgConfig::OCIO OpenEXR::OpenEXR relray_oiio ZLIB::ZLIB TinyGLTF::TinyGLTF GTest::gtest_main
  relray_cli)
target_compile_definitions(relray_tests PRIVATE
  RELRAY_CLI="$<TARGET_FILE:relray>"
  RELRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RELRAY_INSTALL_PREFIX="${CMAKE_INSTALL_PREFIX}"
  RELRAY_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
add_dependencies(relray_tests relray)
# Every test requires the fixture whose cleanup scans the images they wrote for NaN/inf
# (output_scan_test.cpp), so ctest runs the scan after all of them.
gtest_discover_tests(relray_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED relray_outputs)
add_test(NAME OutputScan.AfterAllTests COMMAND relray_tests --gtest_filter=OutputScan.*)
set_tests_properties(OutputScan.AfterAllTests PROPERTIES FIXTURES_CLEANUP relray_outputs
  ENVIRONMENT RELRAY_SCAN_OUTPUTS=1 TIMEOUT 300)

# The module order of the include graph (relativity -> ... -> cli), as a test of its own.
add_test(NAME ModuleOrder.HeadersPointDownOnly
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_module_order.cmake)

# The Python API (docs/python.md): pytest against the CLI and OpenImageIO's Python binding,
# with the module imported from the build tree.
if(RELRAY_BUILD_PYTHON)
  add_test(NAME python.api
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp/python
            ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.api PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RELRAY_BIN=$<TARGET_FILE:relray>;RELRAY_SOURCE_DIR=${PROJECT_SOURCE_DIR};RELRAY_BUILD_DIR=${CMAKE_BINARY_DIR};MPLBACKEND=Agg")
endif()

# tools/slurm-frames.sh as a real Slurm job array on a one-node cluster of localhost
# (tools/slurm-check.sh starts munged, slurmctld and slurmd itself). It needs root and
# slurm-wlm; elsewhere it exits 77 with the reason (skipped), unless RELRAY_REQUIRE_SLURM=1
# (tools/fresh-root-check.sh sets it), which makes that a failure. It stops itself after
# 240 s, within the timeout, so that its own clean-up stops the daemons.
add_test(NAME SlurmFrames.RealJobArrayOnLocalhost
  COMMAND bash ${PROJECT_SOURCE_DIR}/tools/slurm-check.sh --relray $<TARGET_FILE:relray>)
set_tests_properties(SlurmFrames.RealJobArrayOnLocalhost PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The plot scripts (tools/plot-spectrum.py, tools/converge.py --plot-only) with the system
# Python, which has matplotlib; exit 77 (skipped) where it has not.
add_test(NAME PlotScripts.SpectrumCsvAndConvergencePlots
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_check.py $<TARGET_FILE:relray>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/plot_check)
set_tests_properties(PlotScripts.SpectrumCsvAndConvergencePlots PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
  ENVIRONMENT MPLBACKEND=Agg)

# The commands of README.md and docs/tutorial.md, run as written in a scratch folder, with
# the files they write and the scene files the tutorial shows checked (tools/doc-commands.py
# states the convention; docs/development.md). Not in the sanitizer build: its renders and
# its video repeat what the end-to-end tests run sanitized (as FramesToVideo.* is left out
# there), and the release build of the README's test command runs it.
if(NOT RELRAY_SANITIZE)
  add_test(NAME docs.commands
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/doc-commands.py --build ${CMAKE_BINARY_DIR})
  set_tests_properties(docs.commands PROPERTIES TIMEOUT 600)
endif()
