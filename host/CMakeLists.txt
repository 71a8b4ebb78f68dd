add_library(emovae_nn STATIC nn/backend.cpp nn/cpu_backend.cpp nn/vulkan_backend.cpp nn/philox.cpp)
target_include_directories(emovae_nn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(emovae_nn PUBLIC emovae_compute Eigen3::Eigen OpenMP::OpenMP_CXX)
# Philox's normal draws must round like the `precise` GLSL twin: no fused multiply-adds.
set_source_files_properties(nn/philox.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# GCC 12 reports uninitialised lanes inside its own AVX-512 intrinsics when Eigen inlines them.
target_compile_options(emovae_nn PUBLIC $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

add_executable(emovae cli/main.cpp cli/commands.cpp cli/devices_command.cpp)
target_link_libraries(emovae PRIVATE emovae_nn CLI11::CLI11)
