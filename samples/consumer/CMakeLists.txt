cmake_minimum_required(VERSION 3.21)
project(knotmark_consumer LANGUAGES CXX)
# No CMAKE_CXX_STANDARD: the package's targets require the C++20 its headers use.

find_package(knotmark 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE knotmark::knotmark)
