find_package(GTest REQUIRED)
find_package(PCL 1.10 REQUIRED CONFIG COMPONENTS common filters)
include(GoogleTest)

function(layerscan_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE layerscan::core GTest::gtest_main pcl_common)
  target_include_directories(${name} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  layerscan_set_warnings(${name})
  layerscan_set_sanitizers(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)  # a hang fails
endfunction()

layerscan_add_test(test_config)
layerscan_add_test(test_virtual_laser)
layerscan_add_test(test_segmentation)
layerscan_add_test(test_floor)
layerscan_add_test(test_depth_projection)  # the core's private depth_projection.hpp
target_include_directories(test_depth_projection PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
layerscan_add_test(test_thread_pool)  # the core's private thread_pool.hpp
target_include_directories(test_thread_pool PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
target_link_libraries(test_floor PRIVATE layerscan::sim)
layerscan_add_test(test_range_cut)
target_link_libraries(test_range_cut PRIVATE layerscan::sim)
layerscan_add_test(test_allocations)  # replaces operator new: a binary of its own
target_link_libraries(test_allocations PRIVATE layerscan::sim)
if(LAYERSCAN_WITH_OPENNI2)
  layerscan_add_test(test_openni2_grabber)
  target_link_libraries(test_openni2_grabber PRIVATE layerscan::openni2)
  target_compile_definitions(test_openni2_grabber PRIVATE
                             LAYERSCAN_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
endif()

# The suites whose code has vector kernels, again at each narrower instruction set the processor
# allows (cpu_features.hpp): the same known geometry must come out of every kernel.
foreach(level baseline avx2)
  foreach(suite test_segmentation test_virtual_laser test_depth_projection)
    add_test(NAME ${suite}_simd_${level} COMMAND ${suite})
    set_tests_properties(${suite}_simd_${level} PROPERTIES ENVIRONMENT LAYERSCAN_SIMD=${level}
                                                          TIMEOUT 300)
  endforeach()
endforeach()

# The installed CMake package: install into a prefix, then configure, build and run the example
# consumer against it.
add_test(NAME install_consumer_example
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/cpp/examples/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                 -DBUILD_TYPE=$<CONFIG>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
