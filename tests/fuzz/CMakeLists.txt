# libFuzzer harnesses (LAYERSCAN_FUZZ=ON with clang): make fuzz, and a short run in make test.
find_package(PCL 1.10 REQUIRED CONFIG COMPONENTS common)
foreach(name fuzz_process_scan fuzz_process_points fuzz_config fuzz_pcd)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE layerscan::core layerscan::io)
  target_include_directories(${name} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
