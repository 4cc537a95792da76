add_subdirectory(cpp)
add_subdirectory(bench/cpp)
