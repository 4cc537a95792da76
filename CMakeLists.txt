cmake_minimum_required(VERSION 3.16...3.31)
# C is enabled because VTK's CMake config (pulled in through PCL) asks for MPI's C component.
project(layerscan VERSION 0.1.0 LANGUAGES C CXX)

option(LAYERSCAN_BUILD_PYTHON "Build the layerscan._core Python extension" OFF)
option(LAYERSCAN_BUILD_TESTS "Build the C++ tests (GoogleTest, ctest)" OFF)
option(LAYERSCAN_INSTALL_CPP "Install headers, library and the CMake package" ON)
option(LAYERSCAN_WERROR "Treat warnings as errors" OFF)
option(LAYERSCAN_WITH_OPENNI2 "Build the OpenNI2 grabber (layerscan::openni2)" ON)
option(LAYERSCAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LAYERSCAN_FUZZ "Build the libFuzzer harnesses (clang; everything instrumented)" OFF)
option(LAYERSCAN_SIMD_EMULATION
       "Test build: the AVX2 and AVX-512 kernels in portable code (SIMDe), run on any x86-64" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

include(GNUInstallDirs)
find_package(Threads REQUIRED)

if(LAYERSCAN_FUZZ)  # coverage and sanitizers on every target, the fuzzer's main on the harnesses
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_subdirectory(cpp)
if(LAYERSCAN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(LAYERSCAN_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
if(LAYERSCAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
