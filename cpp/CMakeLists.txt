# layerscan::core, the C++ library: no Python in it.
include(cmake/layerscan_warnings.cmake)

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(PCL 1.10 REQUIRED CONFIG COMPONENTS common filters sample_consensus search)

configure_file(include/layerscan/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/layerscan/version.hpp @ONLY)

add_library(layerscan_core STATIC
  src/breakpoints.cpp
  src/camera_pose.cpp
  src/circle_fit.cpp
  src/config.cpp
  src/curvature.cpp
  src/landmarks.cpp
  src/line_fit.cpp
  src/oni_writer.cpp
  src/depth_image.cpp
  src/depth_projection.cpp
  src/extractor.cpp
  src/floor.cpp
  src/interlaced_sweeps.cpp
  src/passthrough_slicer.cpp
  src/cloud_projection.cpp
  src/pose_sanity.cpp
  src/range_cut.cpp
  src/presets.cpp
  src/range_noise.cpp
  src/scratch.cpp
  src/segmentation.cpp
  src/simd.cpp
  src/thread_pool.cpp
  src/virtual_laser.cpp)
add_library(layerscan::core ALIAS layerscan_core)
set_target_properties(layerscan_core PROPERTIES EXPORT_NAME core OUTPUT_NAME layerscan_core
                                                POSITION_INDEPENDENT_CODE ON)
target_compile_features(layerscan_core PUBLIC cxx_std_17)
target_include_directories(layerscan_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(layerscan_core PUBLIC Eigen3::Eigen PRIVATE pcl_common pcl_filters pcl_sample_consensus pcl_search Threads::Threads)
# PCL headers are used only in the .cpp files, so PCL stays out of the public interface.
target_include_directories(layerscan_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
layerscan_set_warnings(layerscan_core)
layerscan_set_sanitizers(layerscan_core)
if(LAYERSCAN_SIMD_EMULATION)
  find_path(SIMDE_INCLUDE_DIR simde/x86/avx512.h REQUIRED)  # Debian: libsimde-dev
  target_include_directories(layerscan_core SYSTEM PRIVATE ${SIMDE_INCLUDE_DIR})
  target_compile_definitions(layerscan_core PRIVATE LAYERSCAN_SIMD_EMULATION)
  # SIMDe passes 64-byte vectors by value, of which GCC notes an ABI change of GCC 4.6.
  target_compile_options(layerscan_core PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)
endif()
# The depth and cloud kernels take a square root per pixel (point) and a division per reading
# edge (point): without errno
# and floating-point traps (neither is looked at), their loops vectorise.
set_source_files_properties(src/depth_projection.cpp src/cloud_projection.cpp PROPERTIES COMPILE_OPTIONS
                            "$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno;-fno-trapping-math>")
# The cloud kernel's AVX-512 build must compute the ranges as the scalar ScanBinner does (the
# reference path compares them bit for bit): no fused multiply-adds there.
# Likewise the vector kernels of eqs. 1-3 (curvature.cpp), of the noise estimate
# (range_noise.cpp), of the breakpoint detector and of the interlaced sweeps' offsets: the same
# supports, kappa, deviations, jumps and mended ranges as their scalar loops.
set_property(SOURCE src/cloud_projection.cpp src/curvature.cpp src/range_noise.cpp src/breakpoints.cpp
             src/interlaced_sweeps.cpp APPEND
             PROPERTY COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>")
# The circle fit's sums over the points vectorise as reductions (omp simd, no OpenMP runtime).
# Clang reports an omp simd loop it leaves scalar (as it does under the sanitizers of the fuzz
# build): a missed optimisation, not a fault in the code.
set_property(SOURCE src/circle_fit.cpp APPEND PROPERTY COMPILE_OPTIONS
             "$<$<CXX_COMPILER_ID:GNU,Clang>:-fopenmp-simd;-fno-math-errno;-fno-trapping-math>"
             "$<$<CXX_COMPILER_ID:Clang>:-Wno-pass-failed>")

# layerscan::sim, the RGB-D scene simulator (ray casting, noise models) used to judge accuracy.
add_library(layerscan_sim STATIC src/sim/raycast.cpp)
add_library(layerscan::sim ALIAS layerscan_sim)
set_target_properties(layerscan_sim PROPERTIES EXPORT_NAME sim POSITION_INDEPENDENT_CODE ON)
target_link_libraries(layerscan_sim PUBLIC layerscan_core)
layerscan_set_warnings(layerscan_sim)
layerscan_set_sanitizers(layerscan_sim)

# layerscan::io, file readers that need PCL's io (and so VTK): kept out of layerscan::core.
find_package(PCL 1.10 REQUIRED CONFIG COMPONENTS io)
add_library(layerscan_io STATIC src/io/pcd_file.cpp)
add_library(layerscan::io ALIAS layerscan_io)
set_target_properties(layerscan_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)
target_include_directories(layerscan_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(layerscan_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(layerscan_io PRIVATE pcl_common pcl_io)
layerscan_set_warnings(layerscan_io)
layerscan_set_sanitizers(layerscan_io)

# layerscan::openni2, live capture through OpenNI2 (which has no CMake config: pkg-config).
if(LAYERSCAN_WITH_OPENNI2)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
  add_library(layerscan_openni2 STATIC src/openni2/openni2_grabber.cpp)
  add_library(layerscan::openni2 ALIAS layerscan_openni2)
  set_target_properties(layerscan_openni2 PROPERTIES EXPORT_NAME openni2 POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(layerscan_openni2 PUBLIC layerscan_core Threads::Threads
                                          PRIVATE PkgConfig::OPENNI2)
  layerscan_set_warnings(layerscan_openni2)
  layerscan_set_sanitizers(layerscan_openni2)
  set(LAYERSCAN_EXPORTED_TARGETS layerscan_core layerscan_sim layerscan_io layerscan_openni2)
else()
  set(LAYERSCAN_EXPORTED_TARGETS layerscan_core layerscan_sim layerscan_io)
endif()

if(LAYERSCAN_INSTALL_CPP)
  include(CMakePackageConfigHelpers)
  install(TARGETS ${LAYERSCAN_EXPORTED_TARGETS} EXPORT layerscanTargets COMPONENT dev
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  if(LAYERSCAN_WITH_OPENNI2)
    install(DIRECTORY include/layerscan DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
            FILES_MATCHING PATTERN "*.hpp")
  else()  # no grabber library, so no grabber header
    install(DIRECTORY include/layerscan DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
            FILES_MATCHING PATTERN "*.hpp" PATTERN "openni2_grabber.hpp" EXCLUDE)
  endif()
  set(LAYERSCAN_PACKAGE_WITH_OPENNI2 ${LAYERSCAN_WITH_OPENNI2})
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/layerscan/version.hpp
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/layerscan COMPONENT dev)
  set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/layerscan)
  install(EXPORT layerscanTargets NAMESPACE layerscan:: DESTINATION ${config_dir} COMPONENT dev)
  configure_package_config_file(cmake/layerscanConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/layerscanConfig.cmake INSTALL_DESTINATION ${config_dir})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/layerscanConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/layerscanConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/layerscanConfigVersion.cmake
          DESTINATION ${config_dir} COMPONENT dev)
endif()
