# libFuzzer targets (tools/fuzz.sh builds and runs them; README "Development").
# Each links only the modules its parser needs, instrumented for coverage, ASan and UBSan.
foreach(_t scene_loader worldline_reader worldline_profile ray_list_reader spectrum_table gltf_loader)
  add_executable(fuzz_${_t} ${_t}_fuzz.cpp)
  target_link_libraries(fuzz_${_t} PRIVATE relray_scene)
  target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer)
endforeach()
# The EXR reader (display, diff, --resume) lives in the io module, with OpenEXR.
add_executable(fuzz_exr_reader exr_reader_fuzz.cpp)
target_link_libraries(fuzz_exr_reader PRIVATE relray_io)
target_link_options(fuzz_exr_reader PRIVATE -fsanitize=fuzzer)
