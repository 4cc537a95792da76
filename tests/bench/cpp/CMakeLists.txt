# tests/bench/cpp: layerscan against C++ baselines (a benchmark that prints figures; make bench
# runs it). Built with the tests so that it keeps compiling, warning-free.
find_package(PCL 1.10 REQUIRED CONFIG COMPONENTS common)
add_executable(bench_baselines bench_baselines.cpp)
target_link_libraries(bench_baselines PRIVATE layerscan::core layerscan::sim pcl_common)
target_include_directories(bench_baselines SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_include_directories(bench_baselines PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp)  # scans.hpp
layerscan_set_warnings(bench_baselines)
layerscan_set_sanitizers(bench_baselines)
# process_scan's output digests and time on real scans (tests/bench/scan_instructions.py).
add_executable(scan_work scan_work.cpp)
target_link_libraries(scan_work PRIVATE layerscan::core)
layerscan_set_warnings(scan_work)
layerscan_set_sanitizers(scan_work)
