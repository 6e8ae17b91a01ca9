cmake_minimum_required(VERSION 3.20)
project(velum VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(VELUM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VELUM_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(VELUM_BUILD_FUZZ "Build libFuzzer harnesses (needs clang)" OFF)
option(VELUM_PYTHON "Build the Python module velum (python/, pybind11)" ON)

if(VELUM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies (CONFIG packages first: CGAL puts its own Find*.cmake on the module path)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(GTest REQUIRED)
find_package(benchmark CONFIG)
find_package(Boost 1.74 REQUIRED)
find_package(NLopt REQUIRED CONFIG)   # for libnest2d (before CGAL, pitfall 2)
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED)
include(CGAL_Eigen3_support)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)
pkg_check_modules(CLIPPER REQUIRED IMPORTED_TARGET polyclipping)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-pdf cairo-png)
pkg_check_modules(DXFLIB REQUIRED IMPORTED_TARGET dxflib)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(SuiteSparse::CHOLMOD UNKNOWN IMPORTED)
set_target_properties(SuiteSparse::CHOLMOD PROPERTIES IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")

# -Wno-restrict: GCC 12 warns falsely on "literal" + std::string (its bug 105651).
set(VELUM_WARNINGS -Wall -Wextra -Wpedantic -Wno-restrict)
set(VELUM_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data/meshes" CACHE PATH "Real test meshes")

# --- one static library per pipeline stage: src/velum/<stage>/*.cpp
function(velum_stage name)
  cmake_parse_arguments(S "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/velum/${name}/*.cpp)
  if(NOT srcs)
    set(srcs ${CMAKE_CURRENT_SOURCE_DIR}/cmake/empty.cpp)
  endif()
  add_library(velum_${name} STATIC ${srcs})
  target_include_directories(velum_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(velum_${name} PRIVATE ${VELUM_WARNINGS})
  target_link_libraries(velum_${name} PUBLIC ${S_DEPS})
endfunction()

velum_stage(core     DEPS Eigen3::Eigen SuiteSparse::CHOLMOD Threads::Threads TBB::tbb)
velum_stage(examples DEPS velum_core)
velum_stage(mesh     DEPS velum_core CGAL::CGAL CGAL::Eigen3_support)
velum_stage(field    DEPS velum_core)
velum_stage(layout   DEPS velum_field)
velum_stage(membrane DEPS velum_layout PkgConfig::CBC)
velum_stage(physics  DEPS velum_core)
velum_stage(develop  DEPS velum_physics)
velum_stage(simulate DEPS velum_physics velum_mesh)
velum_stage(pipeline DEPS velum_mesh velum_field velum_layout velum_membrane velum_develop velum_simulate velum_fabricate
  nlohmann_json::nlohmann_json)
velum_stage(support  DEPS velum_mesh velum_membrane PkgConfig::CBC nlohmann_json::nlohmann_json)
velum_stage(fabricate DEPS velum_core PkgConfig::CLIPPER PkgConfig::CAIRO PkgConfig::DXFLIB)
# libnest2d is header-only and does not compile as C++20 (DEPENDENCIES.md pitfall 1):
# its only TU lives in src/velum/fabricate/nesting/ (outside the stage glob), built as C++17.
find_path(LIBNEST2D_INCLUDE_DIR libnest2d/libnest2d.hpp REQUIRED)
add_library(libnest2d INTERFACE)
target_include_directories(libnest2d SYSTEM INTERFACE ${LIBNEST2D_INCLUDE_DIR})
target_compile_definitions(libnest2d INTERFACE
  LIBNEST2D_THREADING_std LIBNEST2D_GEOMETRIES_clipper LIBNEST2D_OPTIMIZER_nlopt)
target_link_libraries(libnest2d INTERFACE PkgConfig::CLIPPER NLopt::nlopt Boost::headers Threads::Threads)
add_library(velum_nesting STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/velum/fabricate/nesting/nest.cpp)
target_include_directories(velum_nesting PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(velum_nesting PRIVATE libnest2d)
set_target_properties(velum_nesting PROPERTIES CXX_STANDARD 17)
target_link_libraries(velum_fabricate PUBLIC velum_nesting)
velum_stage(report   DEPS velum_pipeline velum_simulate PkgConfig::CAIRO nlohmann_json::nlohmann_json)
# The whole of `velum design`: the design, its patterns, the simulation check, the supports, the folder.
# report.html's 3D view: web/report-viewer.js bundled with three.js (from the
# npm registry, scripts/web.sh) by Debian's esbuild into one minified script,
# compiled into the report stage as a string, so the page stays one offline file.
find_program(VELUM_ESBUILD esbuild)
if(NOT VELUM_ESBUILD)
  message(FATAL_ERROR "esbuild was not found: it bundles report.html's 3D view. "
                      "Install the packages of scripts/debian-packages.txt (scripts/setup.sh).")
endif()
set(VELUM_GENERATED ${CMAKE_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${VELUM_GENERATED}/report_viewer_js.cpp
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/web.sh ${CMAKE_BINARY_DIR}
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${CMAKE_BINARY_DIR}/web-deps/node_modules
          ${VELUM_ESBUILD} ${CMAKE_CURRENT_SOURCE_DIR}/web/report-viewer.js --bundle --minify --format=iife
          --target=es2020 --log-level=warning --outfile=${VELUM_GENERATED}/report-viewer.min.js
  COMMAND ${CMAKE_COMMAND} -DIN=${VELUM_GENERATED}/report-viewer.min.js -DOUT=${VELUM_GENERATED}/report_viewer_js.cpp
          -DNAME=kViewerJs -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_js.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/report-viewer.js ${CMAKE_CURRENT_SOURCE_DIR}/web/package-lock.json
          ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_js.cmake ${CMAKE_CURRENT_SOURCE_DIR}/scripts/web.sh
  COMMENT "Bundling report.html's 3D view (three.js, esbuild)"
  VERBATIM)
target_sources(velum_report PRIVATE ${VELUM_GENERATED}/report_viewer_js.cpp)
set_source_files_properties(${VELUM_GENERATED}/report_viewer_js.cpp PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)
velum_stage(run      DEPS velum_report velum_support velum_fabricate nlohmann_json::nlohmann_json)

add_library(velum INTERFACE)
target_link_libraries(velum INTERFACE velum_run velum_pipeline velum_simulate velum_support velum_fabricate velum_report velum_examples)

# --- the command line
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(velum_cli ${app_srcs})
set_target_properties(velum_cli PROPERTIES OUTPUT_NAME velum)
target_compile_options(velum_cli PRIVATE ${VELUM_WARNINGS})
target_compile_definitions(velum_cli PRIVATE VELUM_VERSION="${PROJECT_VERSION}")
target_link_libraries(velum_cli PRIVATE velum CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
# CLI11 2.1 is header-only and costs ~8 s of compile per translation unit that includes it:
# the commands build as two unity batches, so ./run compiles it twice, not 14 times.
set_target_properties(velum_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
# `velum serve`: HTTP from Debian's cpp-httplib; the editor page (web/) and
# three.js (from the npm registry, fetched by scripts/web.sh) in build/web.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(velum_cli PRIVATE PkgConfig::HTTPLIB)
set(VELUM_WEB_DIR ${CMAKE_BINARY_DIR}/web)
foreach(f index.html editor.js)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/web/${f} ${VELUM_WEB_DIR}/${f} COPYONLY)
endforeach()
target_compile_definitions(velum_cli PRIVATE VELUM_WEB_DIR="${VELUM_WEB_DIR}")

# --- tests: one executable per folder tests/<name>/*.cpp. It links the stage
# library of the same name (when there is one) plus mesh/ and examples/, so a
# stage's tests build without the rest of the pipeline; tests/cli links all and
# runs the real binary.
enable_testing()
include(GoogleTest)
file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/tests/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir})
    get_filename_component(stage ${dir} NAME)
    file(GLOB tsrcs CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(tsrcs)
      add_executable(test_${stage} ${tsrcs})
      target_compile_options(test_${stage} PRIVATE ${VELUM_WARNINGS})
      target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
      target_compile_definitions(test_${stage} PRIVATE
        VELUM_DATA_DIR="${VELUM_DATA_DIR}" VELUM_CLI="$<TARGET_FILE:velum_cli>")
      if(stage STREQUAL "cli" OR stage STREQUAL "faults")  # both run the real binary
        target_link_libraries(test_${stage} PRIVATE velum)
        add_dependencies(test_${stage} velum_cli)
      elseif(TARGET velum_${stage})
        target_link_libraries(test_${stage} PRIVATE velum_${stage})
      endif()
      target_link_libraries(test_${stage} PRIVATE velum_mesh velum_examples GTest::gtest_main GTest::gmock
        nlohmann_json::nlohmann_json)
      gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS ${stage})
    endif()
  endif()
endforeach()

# --- the Python module: build/python/velum (import with PYTHONPATH=build/python)
if(VELUM_PYTHON)
  # Debian's python3 (its numpy and pytest packages), not one a version manager puts first on PATH.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 REQUIRED CONFIG)
  pybind11_add_module(velum_python MODULE NO_EXTRAS python/velum_module.cpp)  # NO_EXTRAS: no LTO (the static libraries have none)
  set_target_properties(velum_python PROPERTIES OUTPUT_NAME _velum
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/velum)
  target_compile_options(velum_python PRIVATE ${VELUM_WARNINGS})
  target_compile_definitions(velum_python PRIVATE VELUM_VERSION="${PROJECT_VERSION}")
  target_link_libraries(velum_python PRIVATE velum nlohmann_json::nlohmann_json)
  foreach(f __init__.py __init__.pyi py.typed)
    configure_file(python/velum/${f} ${CMAKE_BINARY_DIR}/python/velum/${f} COPYONLY)
  endforeach()
  # cmake --install: Debian's python3 reads <prefix>/lib/python3.X/dist-packages (/usr/local by default).
  set(VELUM_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the velum package, relative to the prefix")
  install(TARGETS velum_python LIBRARY DESTINATION ${VELUM_PYTHON_INSTALL_DIR}/velum)
  install(FILES python/velum/__init__.py python/velum/__init__.pyi python/velum/py.typed
    DESTINATION ${VELUM_PYTHON_INSTALL_DIR}/velum)
  add_test(NAME python COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/tests)
  set_tests_properties(python PROPERTIES LABELS python TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VELUM_CLI=$<TARGET_FILE:velum_cli>;VELUM_DATA_DIR=${VELUM_DATA_DIR}")
endif()

# report.html and the editor page in a headless browser: these tests exist
# only where chromium is installed at configure time.
find_program(VELUM_CHROMIUM NAMES chromium chromium-browser)
if(NOT VELUM_CHROMIUM AND "$ENV{CI}" STREQUAL "true")
  message(FATAL_ERROR "CI=true but chromium was not found: the report.html browser tests (tests/report/test_browser.cpp) "
                      "would not run. Install the packages of scripts/debian-packages.txt (scripts/setup.sh).")
endif()
if(TARGET test_report AND VELUM_CHROMIUM)
  target_compile_definitions(test_report PRIVATE VELUM_CHROMIUM="${VELUM_CHROMIUM}")
endif()
# tests/cli/test_cli_serve.cpp: the editor's HTTP API (cpp-httplib's client) and its page in Chromium.
if(TARGET test_cli)
  target_link_libraries(test_cli PRIVATE PkgConfig::HTTPLIB)
  if(VELUM_CHROMIUM)
    target_compile_definitions(test_cli PRIVATE VELUM_CHROMIUM="${VELUM_CHROMIUM}")
  endif()
endif()

# --- benchmarks
if(VELUM_BUILD_BENCH AND benchmark_FOUND)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${bench_srcs})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_definitions(${name} PRIVATE VELUM_DATA_DIR="${VELUM_DATA_DIR}")
    target_link_libraries(${name} PRIVATE velum benchmark::benchmark)
  endforeach()
endif()
