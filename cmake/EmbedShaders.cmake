# Compiles each GLSL compute shader to SPIR-V with glslangValidator and embeds the words in a
# C++ source of its own, so that editing one .comp rebuilds one small object file and relinks.
# glslang's --depfile makes CMake track #include'd GLSL files too. A generated table names every
# kernel, which also keeps every kernel's object in the link.
function(emovae_embed_shaders target)
  set(sources "")
  set(declarations "")
  set(entries "")
  foreach(comp ${ARGN})
    get_filename_component(name ${comp} NAME_WE)
    set(src ${CMAKE_CURRENT_SOURCE_DIR}/${comp})
    set(hdr ${CMAKE_CURRENT_BINARY_DIR}/spv/${name}.spv.h)
    set(cpp ${CMAKE_CURRENT_BINARY_DIR}/spv/${name}.cpp)
    add_custom_command(
      OUTPUT ${hdr}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/spv
      COMMAND ${GLSLANG} --target-env vulkan1.1 --quiet -Os --vn spv_${name}
              --depfile ${hdr}.d -o ${hdr} ${src}
      DEPENDS ${src}
      DEPFILE ${hdr}.d
      COMMENT "glslang ${name}.comp"
      VERBATIM)
    file(CONFIGURE OUTPUT ${cpp} CONTENT
"#include <cstdint>
#include <span>
#include \"${name}.spv.h\"
namespace emovae::shaders::generated {
extern const std::span<const uint32_t> ${name};
constinit const std::span<const uint32_t> ${name}(spv_${name});
}
")
    set_source_files_properties(${cpp} PROPERTIES OBJECT_DEPENDS ${hdr})
    list(APPEND sources ${cpp} ${hdr})
    string(APPEND declarations "extern const std::span<const uint32_t> ${name};\n")
    string(APPEND entries "    {\"${name}\", &generated::${name}},\n")
  endforeach()
  set(table ${CMAKE_CURRENT_BINARY_DIR}/spv/shader_table.cpp)
  file(CONFIGURE OUTPUT ${table} CONTENT
"#include \"shader_registry.h\"
namespace emovae::shaders {
namespace generated {
${declarations}}
const std::span<const KernelEntry> kernel_table() {
  static const KernelEntry entries[] = {
${entries}  };
  return entries;
}
}  // namespace emovae::shaders
")
  add_library(${target} STATIC ${sources} ${table} ${CMAKE_CURRENT_SOURCE_DIR}/shader_registry.cpp)
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/spv)
endfunction()
