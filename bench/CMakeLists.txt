find_package(benchmark CONFIG REQUIRED)
file(GLOB _bench_src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
add_executable(relray_bench ${_bench_src})
target_link_libraries(relray_bench PRIVATE relray_engine benchmark::benchmark)
