find_package(benchmark CONFIG REQUIRED)
# The benchmarks (*_bench.cpp) and their shared helpers (bench_rays.cpp: the raw-Embree baseline).
file(GLOB _bench_src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(relray_bench ${_bench_src})
target_link_libraries(relray_bench PRIVATE relray_cli benchmark::benchmark)
target_compile_definitions(relray_bench PRIVATE RELRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(RELRAY_BUILD_TESTS)
  # tools/bench.py's table at tiny sizes (RELRAY_BENCH_SMOKE=1, bench/bench_rays.h): every
  # benchmark of the table runs, the baselines cast relray's own rays (same_rays), and the
  # table is made (not written to docs/benchmarks.md).
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME bench.smoke
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/bench.py --smoke $<TARGET_FILE:relray_bench>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(bench.smoke PROPERTIES TIMEOUT 300)
endif()
