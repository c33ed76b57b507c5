cmake_minimum_required(VERSION 3.25)
project(xrl VERSION 0.1.0 LANGUAGES CXX)

# The C++ standard is set once, here, for every target.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# compile_commands.json for clang-tidy (scripts/check_style.sh).
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(XRL_BUILD_TESTS "Build the GoogleTest suites and register them with CTest" ON)
option(XRL_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(XRL_WERROR "Treat compiler warnings as errors" OFF)
option(XRL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets in tests/fuzz (clang only; every target gets coverage instrumentation).
option(XRL_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
# The networks' speed depends on SIMD width (AVX-512 is ~4x the baseline x86-64 target). The
# environments stay bit-exact either way: FMA contraction is off and libm is called as is.
option(XRL_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Threads REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
# Debian 12 ships no CMake config for Protobuf: module mode.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# Debian's libonnx-dev ships a CMake config with the targets onnx and onnx_proto (no ONNX::
# namespace; ONNX_ML=1 and ONNX_NAMESPACE=onnx come with them). Only core/export links them.
find_package(ONNX 1.12 CONFIG REQUIRED)

# Project-wide compile flags live on an interface target that every xrl target links.
add_library(xrl_build_flags INTERFACE)
target_compile_options(xrl_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  # Gymnasium-exact dynamics: no FMA contraction, no fast-math (golden/SPEC.md §0).
  -ffp-contract=off -fno-fast-math)
if(XRL_NATIVE)
  # GCC 12 reports false "(may be) used uninitialized" on the deliberately undefined operand of its
  # own AVX-512 intrinsics when Eigen's packet math is inlined (GCC bug 105593). Both warnings stay
  # on in the non-native sanitizer build.
  target_compile_options(xrl_build_flags INTERFACE -march=native
    $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized -Wno-uninitialized>)
endif()
if(XRL_WERROR)
  target_compile_options(xrl_build_flags INTERFACE -Werror)
endif()
if(XRL_SANITIZE)
  target_compile_options(xrl_build_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(xrl_build_flags INTERFACE -fsanitize=address,undefined)
endif()
if(XRL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "XRL_FUZZ needs clang (libFuzzer): configure with CXX=clang++-15")
  endif()
  target_compile_options(xrl_build_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(server)
add_subdirectory(client)

if(XRL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(XRL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
