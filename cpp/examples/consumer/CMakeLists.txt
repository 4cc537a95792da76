# A C++ program outside the project that uses the installed layerscan package.
cmake_minimum_required(VERSION 3.16...3.31)
project(layerscan_consumer LANGUAGES C CXX)

find_package(layerscan CONFIG REQUIRED)

add_executable(layerscan_consumer main.cpp)
target_link_libraries(layerscan_consumer PRIVATE layerscan::core)
