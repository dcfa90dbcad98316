# A project that uses tgq as an installed package:
#   cmake -S examples/consumer -B build/consumer -DCMAKE_PREFIX_PATH=<tgq prefix>
cmake_minimum_required(VERSION 3.18)
project(tgq_consumer LANGUAGES CXX)
# CGAL's config (pulled in for the link) warns about an empty build type.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(tgq 0.1 CONFIG REQUIRED)

add_executable(tgq_consumer main.cpp)
target_compile_features(tgq_consumer PRIVATE cxx_std_17)
target_link_libraries(tgq_consumer PRIVATE tgq::tgq)
