# libFuzzer targets for tsubu's importers: a project of its own, configured
# with clang, so the main build keeps its compiler and flags:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ && cmake --build build-fuzz
# tools/fuzz.sh does that and runs every target for a bounded time.
cmake_minimum_required(VERSION 3.25)
project(tsubu_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
find_package(glm REQUIRED)
find_package(ZLIB REQUIRED)
find_package(pugixml REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(TBB REQUIRED)  # parallel_for: zlib blocks of VTK XML inflate in parallel

set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
# Only what the importers need: core arrays and errors, objects, lib/io readers
# (not the writers; image_stack.cpp brings OpenImageIO, not fuzzed: it reads files).
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${ROOT}/lib/io/*_reader.cpp)
add_library(tsubu_io_fuzz STATIC ${IO_SOURCES}
  ${ROOT}/lib/io/input_stream.cpp ${ROOT}/lib/io/scalar_reader.cpp
  ${ROOT}/lib/io/import_support.cpp ${ROOT}/lib/io/importer.cpp ${ROOT}/lib/io/volume_data.cpp
  ${ROOT}/lib/io/vtk_legacy_cells.cpp ${ROOT}/lib/io/vtk_xml_data.cpp ${ROOT}/lib/io/kvsml_geometry.cpp
  ${ROOT}/lib/io/image_stack.cpp
  ${ROOT}/lib/core/array.cpp ${ROOT}/lib/core/error.cpp ${ROOT}/lib/core/large_allocation.cpp
  ${ROOT}/lib/core/parallel.cpp
  ${ROOT}/lib/object/object.cpp ${ROOT}/lib/object/point_object.cpp
  ${ROOT}/lib/object/line_object.cpp ${ROOT}/lib/object/polygon_object.cpp
  ${ROOT}/lib/object/structured_volume_object.cpp ${ROOT}/lib/object/unstructured_volume_object.cpp
  ${ROOT}/lib/object/validate_util.cpp)
target_include_directories(tsubu_io_fuzz PUBLIC ${ROOT}/include ${ROOT}/lib)
target_link_libraries(tsubu_io_fuzz PUBLIC glm::glm ZLIB::ZLIB pugixml::pugixml
  OpenImageIO::OpenImageIO TBB::tbb)
set(FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
  -fno-omit-frame-pointer -g -O1)
target_compile_options(tsubu_io_fuzz PUBLIC ${FUZZ_FLAGS})

foreach(format vtk ply stl obj nrrd raw ucd vtk-xml avs-field kvsml)
  add_executable(fuzz_${format} fuzz_importer.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE TSUBU_FUZZ_FORMAT="${format}")
  target_link_libraries(fuzz_${format} PRIVATE tsubu_io_fuzz)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
