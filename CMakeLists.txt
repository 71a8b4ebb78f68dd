cmake_minimum_required(VERSION 3.25)
project(emovae VERSION 0.3.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(EMOVAE_NATIVE "Compile for this machine's CPU (-march=native): the Eigen backend's speed depends on it" ON)
option(EMOVAE_WERROR "Treat warnings as errors" OFF)

# {VK_STRUCTURE_TYPE_...} with the rest value-initialised is the Vulkan idiom.
add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
# GCC 12 false positive on std::string concatenation (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()
if(EMOVAE_WERROR)
  add_compile_options(-Werror)
endif()
if(EMOVAE_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_path(VULKAN_HEADERS_DIR vulkan/vulkan.h REQUIRED)
find_path(GLM_DIR glm/glm.hpp REQUIRED)
find_path(STB_DIR stb_image.h PATHS /usr/include/stb REQUIRED)  # the tests read PNG files back
find_package(PkgConfig REQUIRED)
pkg_check_modules(Cairo REQUIRED IMPORTED_TARGET cairo cairo-svg)
find_program(GLSLANG glslangValidator REQUIRED)
# The Python package links the static libraries into a shared module.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Debian's python3 (with python3-numpy, python3-pytest), before any other on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

include(cmake/EmbedShaders.cmake)
include(cmake/EmbedText.cmake)
add_subdirectory(shaders)
add_subdirectory(compute)
add_subdirectory(host)
add_subdirectory(python)

enable_testing()
add_subdirectory(tests)
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
