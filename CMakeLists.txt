cmake_minimum_required(VERSION 3.25)
project(relray VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RELRAY_WERROR "Treat warnings as errors" ON)
option(RELRAY_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RELRAY_BUILD_BENCHMARKS "Build the Google Benchmark target" ON)
# The `relray` Python module (docs/python.md). Off under the sanitizers: an ASan-built
# extension module cannot be imported by an interpreter that was not.
if(RELRAY_SANITIZE OR RELRAY_FUZZ)
  set(_python_default OFF)
else()
  set(_python_default ON)
endif()
option(RELRAY_BUILD_PYTHON "Build the relray Python module (pybind11)" ${_python_default})

# Sanitizers (README "Development"): AddressSanitizer and UndefinedBehaviorSanitizer on
# everything relray builds, with no recovery, so that any report ends the process with an
# error and fails the test that ran it. Meant for clang (the CI uses Debian's clang 14);
# GCC works too.
option(RELRAY_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer (any report fails)" OFF)
# libFuzzer targets in fuzz/ (clang only): every library gets coverage instrumentation.
option(RELRAY_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; implies RELRAY_SANITIZE)" OFF)
if(RELRAY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RELRAY_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(RELRAY_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(RELRAY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

add_compile_options(-Wall -Wextra)
# No errno from the math library: relray never reads it, and without it std::sqrt is the
# sqrt instruction, so the render loop's batch loops run in SIMD lanes. (IEEE results are
# unchanged: this is not -ffast-math.)
add_compile_options(-fno-math-errno)
# No fused multiply-adds unless written: the SIMD batch loops (some compiled for AVX2 as
# well as the baseline, chosen at run time) must give the bits of their scalar forms.
add_compile_options(-ffp-contract=off)
if(RELRAY_WERROR)
  add_compile_options(-Werror)
endif()
# GCC 12 reports a false -Wrestrict inside libstdc++ for `"literal" + std::string` at -O2
# (GCC bug 105329); it is not about our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

# The Python module is a shared object that links the engine's static libraries, so they
# are compiled position-independent; -fno-semantic-interposition keeps GCC inlining and
# calling them directly as without -fPIC (no function of theirs is meant to be replaced).
if(RELRAY_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_compile_options(-fno-semantic-interposition)
  endif()
endif()

# All dependencies come from Debian bookworm (see README "Dependencies").
find_package(embree 3.13 CONFIG REQUIRED)
find_package(TBB 2021 CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
find_package(CLI11 2 CONFIG REQUIRED)
# Debian's shared tinygltf, built with stb_image and nlohmann-json (libtinygltf-dev): link
# the target; no TINYGLTF_IMPLEMENTATION or STB_* implementation macro anywhere.
find_package(TinyGLTF 2.7 CONFIG REQUIRED)
# glTF compression and images, for the scene module only: KHR_draco_mesh_compression
# (libdraco-dev), EXT/KHR_meshopt_compression (libmeshoptimizer-dev) and stb_image's
# header reading before decoding (libstb-dev, the library tinygltf links itself).
find_package(draco CONFIG REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)
find_package(OpenImageIO 2.4 CONFIG REQUIRED)
find_package(OpenEXR 3.1 CONFIG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO>=2.1)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# MurmurHash3 (libmurmurhash-dev), for the render module's Cryptomatte ids only.
pkg_check_modules(MURMURHASH REQUIRED IMPORTED_TARGET libmurmurhash)
# libdeflate (libdeflate-dev), the EXR writer's ZIP and ZIPS encoder (util/deflate.h).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# Intel ISA-L (libisal-dev): util/deflate.h's comparison encoder for the benchmark and tests,
# not relray's (its bytes vary between runs: docs/outputs.md, "Why not Intel ISA-L").
pkg_check_modules(LIBISAL REQUIRED IMPORTED_TARGET libisal)

# Debian's OpenImageIO target names /usr/include/opencv4, which only exists with
# libopencv-core-dev; drop include directories that do not exist so generation works.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_inc)
  set(_oiio_inc_ok)
  foreach(_d IN LISTS _oiio_inc)
    if(EXISTS "${_d}" OR _d MATCHES "\\$<")
      list(APPEND _oiio_inc_ok "${_d}")
    endif()
  endforeach()
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc_ok}")
endif()

# Runtime data (CIE tables) are found next to the binary's install prefix or, in the
# build tree, in the source data/ folder; RELRAY_DATA_DIR overrides both at run time.
set(RELRAY_SOURCE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# One static library per module, linked one way:
# util -> relativity -> spectral -> scene -> geometry -> camera -> render -> io -> cli.
function(relray_module name)
  cmake_parse_arguments(M "" "" "DEPS;PRIVATE_DEPS;SUBDIRS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp")
  # A module's own sub-folders (src/scene/gltf/): named, so that src/io/oiio/ (a separate
  # shared library) stays out of relray_io.
  foreach(_sub IN LISTS M_SUBDIRS)
    file(GLOB _sub_src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/${_sub}/*.cpp")
    list(APPEND _src ${_sub_src})
  endforeach()
  add_library(relray_${name} STATIC ${_src})
  target_include_directories(relray_${name} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
  target_link_libraries(relray_${name} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  target_compile_definitions(relray_${name} PRIVATE
    RELRAY_VERSION="${PROJECT_VERSION}"
    RELRAY_SOURCE_DATA_DIR="${RELRAY_SOURCE_DATA_DIR}"
    RELRAY_INSTALL_DATA_DIR="${CMAKE_INSTALL_PREFIX}/share/relray")
endfunction()

# util: text, file and digest helpers that know nothing of relray's physics or scenes.
relray_module(util PRIVATE_DEPS ZLIB::ZLIB OpenSSL::Crypto PkgConfig::LIBDEFLATE PkgConfig::LIBISAL)
relray_module(relativity DEPS relray_util glm::glm)
relray_module(spectral DEPS relray_relativity)
relray_module(scene SUBDIRS json formats gltf DEPS relray_spectral nlohmann_json::nlohmann_json PRIVATE_DEPS TinyGLTF::TinyGLTF draco::draco
  meshoptimizer::meshoptimizer PkgConfig::STB)
relray_module(geometry DEPS relray_scene PRIVATE_DEPS embree)
relray_module(camera DEPS relray_geometry)
relray_module(render DEPS relray_camera TBB::tbb PRIVATE_DEPS PkgConfig::MURMURHASH)
relray_module(io DEPS relray_render PRIVATE_DEPS OpenEXR::OpenEXR OpenEXR::OpenEXRCore ${CMAKE_DL_LIBS})
target_compile_definitions(relray_io PRIVATE RELRAY_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/lib/relray")
# The io module's image plugin (src/io/image_plugin.h): all the OpenImageIO and OpenColorIO
# code, in a shared library that relray dlopen()s only for display and difference images,
# so a render that writes only EXR does not load OpenImageIO's ~260 shared libraries. It
# is put beside build/relray and installed in lib/relray, the two places relray looks.
add_library(relray_oiio SHARED src/io/oiio/oiio_plugin.cpp)
target_link_libraries(relray_oiio PRIVATE OpenImageIO::OpenImageIO PkgConfig::OCIO)
set_target_properties(relray_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")

# The engine as one static library for users that embed relray.
add_library(relray_engine INTERFACE)
target_link_libraries(relray_engine INTERFACE relray_io)

# The Planck batch's SIMD loops (spectral/planck_table_batch.cpp) select on comparisons
# (util/simd_math.h's special cases), which GCC will not if-convert into SIMD lanes while
# comparisons may trap. relray never reads the floating-point exception flags, and the flag
# changes no result (IEEE operations, rounding and NaN/inf are as before).
# The same for the hits' normalisation loop (geometry/hit_normals.cpp: every lane divides,
# then selects).
set_source_files_properties(src/spectral/planck_table_batch.cpp src/geometry/hit_normals.cpp
                            PROPERTIES COMPILE_OPTIONS -fno-trapping-math)

# The command line: its subcommands as a library (the benchmarks run the real frame-sequence
# code) and main.cpp as the executable.
file(GLOB _cli_src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp")
list(REMOVE_ITEM _cli_src "${CMAKE_CURRENT_SOURCE_DIR}/src/cli/main.cpp")
add_library(relray_cli STATIC ${_cli_src})
target_include_directories(relray_cli PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src/cli")
target_link_libraries(relray_cli PUBLIC relray_engine CLI11::CLI11)
target_compile_definitions(relray_cli PRIVATE RELRAY_VERSION="${PROJECT_VERSION}")
add_executable(relray src/cli/main.cpp)
target_link_libraries(relray PRIVATE relray_cli)
target_compile_definitions(relray PRIVATE RELRAY_VERSION="${PROJECT_VERSION}")
add_dependencies(relray relray_oiio)

# The Python module: the package folder python/relray/ in the build tree (import it with
# PYTHONPATH=build/python) holding __init__.py, the type stub and the extension _core.
# Built for Debian's /usr/bin/python3, the interpreter with python3-numpy (another one can
# be given with -DPython3_EXECUTABLE=...).
if(RELRAY_BUILD_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 CONFIG REQUIRED)
  pybind11_add_module(relray_python MODULE NO_EXTRAS src/python/module.cpp src/python/convert.cpp)
  target_link_libraries(relray_python PRIVATE relray_cli)
  target_compile_definitions(relray_python PRIVATE RELRAY_VERSION="${PROJECT_VERSION}")
  set(_pkg "${CMAKE_BINARY_DIR}/python/relray")
  set_target_properties(relray_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY "${_pkg}")
  foreach(_f __init__.py _core.pyi py.typed)
    configure_file(src/python/relray/${_f} "${_pkg}/${_f}" COPYONLY)
  endforeach()
  # Where `cmake --install` puts the package: the prefix's folder the interpreter reads,
  # lib/python3.X/dist-packages on Debian (whose python3 has /usr/local/lib/python3.X/
  # dist-packages on sys.path), lib/python3.X/site-packages elsewhere.
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
      "import sysconfig; print('dist-packages' if 'deb_system' in sysconfig.get_scheme_names() else 'site-packages')"
    OUTPUT_VARIABLE _py_packages OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(RELRAY_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_py_packages}"
    CACHE STRING "Where cmake --install puts the relray Python package, relative to the prefix")
  install(TARGETS relray_python LIBRARY DESTINATION "${RELRAY_PYTHON_INSTALL_DIR}/relray")
  install(FILES src/python/relray/__init__.py src/python/relray/_core.pyi src/python/relray/py.typed
    DESTINATION "${RELRAY_PYTHON_INSTALL_DIR}/relray")
endif()

# tools/make_rgb_table.cpp: writes data/rgb_to_spectrum_rec709_32.bin by the project's own
# fit (data/SOURCES.md); not installed, not built by default.
add_executable(make_rgb_table EXCLUDE_FROM_ALL tools/make_rgb_table.cpp)
target_link_libraries(make_rgb_table PRIVATE relray_spectral)

install(TARGETS relray RUNTIME DESTINATION bin)
install(TARGETS relray_oiio LIBRARY DESTINATION lib/relray)
install(DIRECTORY data/ DESTINATION share/relray)

if(RELRAY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RELRAY_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(RELRAY_FUZZ)
  add_subdirectory(fuzz)
endif()
