# The Python package: build/python/emovae holds the extension module and the package's files,
# importable with PYTHONPATH=build/python (README). Built for Debian's python3, which has the
# python3-numpy and python3-pytest that scripts/setup.sh installs.
# NO_EXTRAS: no link-time optimisation (its serial-compilation notice is a warning under -Werror).
pybind11_add_module(_emovae NO_EXTRAS bindings.cpp)
target_link_libraries(_emovae PRIVATE emovae_eval)
set(EMOVAE_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/emovae)
set_target_properties(_emovae PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${EMOVAE_PYTHON_DIR})
foreach(file __init__.py __init__.pyi py.typed)
  configure_file(emovae/${file} ${EMOVAE_PYTHON_DIR}/${file} COPYONLY)
endforeach()
# Where the interpreter it was built for finds numpy: another python3 of the same version (a
# pyenv one, say) borrows it from there when it has none of its own.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, os; print(os.path.dirname(os.path.dirname(numpy.__file__)))"
                OUTPUT_VARIABLE EMOVAE_NUMPY_SITE OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE numpy_found)
if(NOT numpy_found EQUAL 0)
  message(FATAL_ERROR "${Python3_EXECUTABLE} has no numpy: apt-get install python3-numpy (scripts/setup.sh does)")
endif()
file(WRITE ${EMOVAE_PYTHON_DIR}/_build.py
     "# Written by CMake: the interpreter this build is for, and where it finds numpy.\n"
     "PYTHON = '${Python3_EXECUTABLE}'\nNUMPY_SITE = '${EMOVAE_NUMPY_SITE}'\n")

# The Blender add-on (python/blender/emovae_blender) with the package beside it, as one zip
# that Blender's "Install from file" takes: build/blender/emovae_blender.zip (module
# emovae_blender). Written to a temporary name and renamed, so a zip that is there is whole.
set(EMOVAE_ADDON_SOURCES __init__.py armature_motion.py bvh_import.py operators.py panel.py)
list(TRANSFORM EMOVAE_ADDON_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/blender/emovae_blender/)
set(EMOVAE_ADDON_ROOT ${CMAKE_BINARY_DIR}/blender)
set(EMOVAE_ADDON_DIR ${EMOVAE_ADDON_ROOT}/emovae_blender)
add_custom_command(
  OUTPUT ${EMOVAE_ADDON_ROOT}/emovae_blender.zip
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${EMOVAE_ADDON_DIR}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${EMOVAE_ADDON_DIR}/emovae
  COMMAND ${CMAKE_COMMAND} -E copy ${EMOVAE_ADDON_SOURCES} ${EMOVAE_ADDON_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:_emovae> ${EMOVAE_PYTHON_DIR}/__init__.py ${EMOVAE_PYTHON_DIR}/_build.py
          ${EMOVAE_PYTHON_DIR}/py.typed ${EMOVAE_ADDON_DIR}/emovae
  COMMAND ${CMAKE_COMMAND} -E chdir ${EMOVAE_ADDON_ROOT} ${CMAKE_COMMAND} -E tar cf emovae_blender.zip.tmp --format=zip emovae_blender
  COMMAND ${CMAKE_COMMAND} -E chdir ${EMOVAE_ADDON_ROOT} ${CMAKE_COMMAND} -E rename emovae_blender.zip.tmp emovae_blender.zip
  DEPENDS _emovae ${EMOVAE_ADDON_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/emovae/__init__.py
  COMMENT "Blender add-on: build/blender/emovae_blender.zip")
add_custom_target(blender_addon ALL DEPENDS ${EMOVAE_ADDON_ROOT}/emovae_blender.zip)
