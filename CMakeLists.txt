cmake_minimum_required(VERSION 3.25)
project(hemline VERSION 0.1.0 DESCRIPTION "Robots perceiving and handling clothes through their openings"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(HEMLINE_BUILD_TESTS "Build the C++ tests" ON)
option(HEMLINE_BUILD_PYTHON "Build the Python bindings" ON)
option(HEMLINE_BUILD_BENCH "Build the benchmarks" ON)
option(HEMLINE_BUILD_APPS "Build the hemline CLI" ON)
option(HEMLINE_FUZZ "Build libFuzzer targets (clang only)" OFF)
option(HEMLINE_WERROR "Treat warnings as errors" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HemlineWarnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCVComponents REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3 REQUIRED)
find_package(liblzf REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(pugixml REQUIRED)
find_package(PNG REQUIRED)

# Where tests and the demo look for the third-party data (never copied into the project).
set(HEMLINE_DEFAULT_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data")

if(HEMLINE_FUZZ)
  # Instrument every library for coverage-guided fuzzing with ASan + UBSan.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
if(HEMLINE_BUILD_APPS)
  add_subdirectory(apps/hemline)
endif()
if(HEMLINE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HEMLINE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(HEMLINE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(HEMLINE_FUZZ)
  add_subdirectory(fuzz)
endif()
