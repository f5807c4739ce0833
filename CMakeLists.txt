cmake_minimum_required(VERSION 3.25)
project(tsubu VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TSUBU_WERROR "Treat warnings as errors (on in CI)" OFF)
option(TSUBU_WITH_TETGEN "Build the optional tsubu_tetgen target (TetGen is AGPL-3.0-or-later)" ON)
option(TSUBU_BUILD_TESTS "Build the test suite" ON)
option(TSUBU_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(TSUBU_BUILD_TOOLS "Build the tsubu command" ON)
option(TSUBU_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

include(GNUInstallDirs)

# Warnings for the project's own targets only. No fast-math anywhere: the hard
# numerical cases and the byte-for-byte determinism both depend on IEEE semantics.
add_library(tsubu_warnings INTERFACE)
target_compile_options(tsubu_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${TSUBU_WERROR}>:-Werror>)
# No contraction into fused multiply-adds either: the SIMD kernels must give
# the scalar code's bytes (lib/render/volume_simd_march.hpp).
add_compile_options(-ffp-contract=off)
if(TSUBU_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(ZLIB REQUIRED)
find_package(pugixml REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB_RECURSE TSUBU_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/lib/core/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lib/object/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lib/io/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lib/filter/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lib/mapper/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lib/render/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lib/scene/*.cpp)
add_library(tsubu SHARED ${TSUBU_SOURCES})
add_library(tsubu::tsubu ALIAS tsubu)
target_include_directories(tsubu PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/lib)
# Public headers expose GLM and tsubu's own types only; the rest stays private.
target_link_libraries(tsubu PUBLIC glm::glm
  PRIVATE tsubu_warnings TBB::tbb embree OpenImageIO::OpenImageIO ZLIB::ZLIB pugixml::pugixml
  nlohmann_json::nlohmann_json)
set_target_properties(tsubu PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
# The walks in lanes inline each lane's segment code (lib/render/tet_packet.hpp):
# eight lanes, with the four-lane form kept for CPUs without AVX2, pass GCC's
# unit growth limit, and it then calls the sweep, the random stream and the
# segment clipping out of line (docs/unstructured_volumes.md, 2026-12-16 20:00).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(
    ${CMAKE_CURRENT_SOURCE_DIR}/lib/render/stochastic_tetrahedra_renderer.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/lib/render/tet_pass_fragments.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/lib/render/tetrahedra_renderer.cpp
    PROPERTIES COMPILE_OPTIONS "--param=inline-unit-growth=200")
endif()

if(TSUBU_WITH_TETGEN)
  find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
  find_library(TETGEN_LIBRARY tet REQUIRED)
  file(GLOB TSUBU_TETGEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/tetgen/*.cpp)
  add_library(tsubu_tetgen SHARED ${TSUBU_TETGEN_SOURCES})
  add_library(tsubu::tsubu_tetgen ALIAS tsubu_tetgen)
  target_include_directories(tsubu_tetgen PRIVATE ${TETGEN_INCLUDE_DIR})
  target_compile_definitions(tsubu_tetgen PRIVATE TETLIBRARY)
  target_link_libraries(tsubu_tetgen PUBLIC tsubu PRIVATE tsubu_warnings ${TETGEN_LIBRARY})
  set_target_properties(tsubu_tetgen PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
endif()

if(TSUBU_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(TSUBU_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TSUBU_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Installation: headers, the library and an exported CMake package, so that
# server code can embed tsubu with find_package(tsubu).
include(CMakePackageConfigHelpers)
set(TSUBU_INSTALL_TARGETS tsubu)
if(TSUBU_WITH_TETGEN)
  list(APPEND TSUBU_INSTALL_TARGETS tsubu_tetgen)
endif()
install(TARGETS ${TSUBU_INSTALL_TARGETS} EXPORT tsubuTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/tsubu DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT tsubuTargets NAMESPACE tsubu:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tsubu)
configure_package_config_file(lib/cmake/tsubuConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/tsubuConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tsubu)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tsubuConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tsubuConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/tsubuConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tsubu)
