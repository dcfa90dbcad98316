cmake_minimum_required(VERSION 3.18)
project(tgq VERSION 0.1.0 LANGUAGES CXX)

# One tree builds the C++ library, its tests and the Python module. The wheel
# (scikit-build-core) installs only the "python" component.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TGQ_BUILD_TESTS "Build the C++ tests (Catch2, ctest)" ON)
option(TGQ_BUILD_PYTHON "Build the Python module tgq._core" OFF)
option(TGQ_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

if(TGQ_SANITIZE)
  # UBSan without the checks ASan already makes (null, object-size) and those
  # tgq's code gives no occasion for (vptr: no dynamic casts; alignment: no
  # type punning): together 30 % of the sanitized compile time (measured on
  # stages/quality.cpp, -O1).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr,alignment,null,object-size
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(toml11 REQUIRED)

# CGAL and GMP stay inside these sources; public headers see std + Eigen only.
file(GLOB TGQ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/stages/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/geometry/*.cpp)
add_library(tgq STATIC ${TGQ_SOURCES})
add_library(tgq::tgq ALIAS tgq)
target_include_directories(tgq
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
# The JSON/TOML parsers are header-only and fully compiled into libtgq.a, so
# consumers of the installed package need not have them (BUILD_INTERFACE).
# CGAL stays: it is exported as a link-only dependency (tgqConfig.cmake finds
# CGAL for it) and brings the GMP/MPFR libraries the archive needs.
target_link_libraries(tgq PUBLIC Eigen3::Eigen
  PRIVATE CGAL::CGAL $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:toml11::toml11>)
target_compile_options(tgq PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# CGAL asserts cost a lot inside hull loops; tgq checks its own invariants.
target_compile_definitions(tgq PRIVATE CGAL_NDEBUG)

if(TGQ_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
  file(GLOB TGQ_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/tests/test_*.cpp)
  add_executable(tgq_tests cpp/tests/main.cpp ${TGQ_TEST_SOURCES})
  if(TGQ_SANITIZE)
    # main.cpp is Catch2's own implementation, not tgq code: instrumenting it
    # costs compile time and tests nothing of tgq.
    set_source_files_properties(cpp/tests/main.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=all")
  endif()
  target_link_libraries(tgq_tests PRIVATE tgq Catch2::Catch2)
  target_include_directories(tgq_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
  target_compile_definitions(tgq_tests PRIVATE TGQ_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests/data")
  include(Catch)
  catch_discover_tests(tgq_tests)
endif()

if(TGQ_BUILD_PYTHON OR SKBUILD)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  if(NOT pybind11_DIR)
    # Outside a wheel build, ask the interpreter where pip put pybind11.
    execute_process(COMMAND ${Python_EXECUTABLE} -m pybind11 --cmakedir
                    OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(_pybind11_dir)
      set(pybind11_DIR ${_pybind11_dir})
    endif()
  endif()
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB TGQ_BIND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp)
  pybind11_add_module(_core MODULE ${TGQ_BIND_SOURCES})
  # One translation unit for all bindings: each file parses pybind11 and Eigen
  # again for a few lines of its own, and compiled one by one they took 105 s
  # of CPU against 21 s together (measured, -O3 with LTO).
  set_target_properties(_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  target_link_libraries(_core PRIVATE tgq)
  install(TARGETS _core LIBRARY DESTINATION tgq COMPONENT python)
endif()

# C++ package: headers, libtgq.a and a CMake config giving tgq::tgq. All of it
# is COMPONENT development so the wheel (install.components = ["python"])
# still ships only the module; `cmake --install build --component development`.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(TGQ_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/tgq)
# Headers go to include/, where tgq's INSTALL_INTERFACE include path points.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include/tgq
        DESTINATION include COMPONENT development FILES_MATCHING PATTERN "*.hpp")
install(TARGETS tgq EXPORT tgqTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
install(EXPORT tgqTargets NAMESPACE tgq:: DESTINATION ${TGQ_INSTALL_CMAKEDIR} COMPONENT development)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/tgqConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/tgqConfig.cmake INSTALL_DESTINATION ${TGQ_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tgqConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tgqConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/tgqConfigVersion.cmake
        DESTINATION ${TGQ_INSTALL_CMAKEDIR} COMPONENT development)
