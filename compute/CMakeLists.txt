add_library(emovae_compute STATIC vk_loader.cpp context.cpp memory.cpp buffer.cpp transfers.cpp kernel.cpp stream.cpp)
target_include_directories(emovae_compute PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/.. ${VULKAN_HEADERS_DIR})
target_compile_definitions(emovae_compute PUBLIC VK_NO_PROTOTYPES)
target_link_libraries(emovae_compute PUBLIC emovae_shaders ${CMAKE_DL_LIBS})
