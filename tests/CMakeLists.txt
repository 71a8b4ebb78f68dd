find_package(GTest REQUIRED)
include(GoogleTest)

add_library(emovae_test_support STATIC support/backends.cpp)
target_link_libraries(emovae_test_support PUBLIC emovae_nn GTest::gtest)

# Every test runs under the validation layers (with synchronization validation) where they are
# installed.
function(emovae_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE emovae_test_support ${ARGN} GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "EMOVAE_VALIDATION=1")
endfunction()

# Tests of the Vulkan backend run a second time with the device's memory treated as a discrete
# GPU's (never mapped, reached through staging copies): the paths a GPU takes, on lavapipe.
# (One variable only: CMake's test discovery cannot pass a list-valued ENVIRONMENT. The tests'
# Vulkan contexts ask for validation themselves: tests/support/backends.h.)
function(emovae_vulkan_test name)
  emovae_test(${name} ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_SUFFIX .discrete_memory
                       PROPERTIES ENVIRONMENT "EMOVAE_VK_MEMORY=discrete")
endfunction()

emovae_vulkan_test(ops_test)
emovae_test(gradient_test emovae_model)
emovae_vulkan_test(philox_test)
emovae_vulkan_test(compute_test)
emovae_test(thread_pool_test)

# No Vulkan driver at all: the loader is pointed at a driver manifest that does not exist.
add_test(NAME NoVulkanDeviceIsAClearError
         COMMAND sh -c "out=$(VK_DRIVER_FILES=/nonexistent/icd.json VK_ICD_FILENAMES=/nonexistent/icd.json \"$0\" devices 2>&1); rc=$?; echo \"$out\"; [ $rc -ne 0 ] && echo \"$out\" | grep -q 'mesa-vulkan-drivers'"
                 $<TARGET_FILE:emovae>)

emovae_test(motion_test emovae_motion)
# Retargeting, on the real captures of other skeletons beside the project (skipped without them).
emovae_test(retarget_test emovae_model)
# Feet kept on the ground: IK, planted frames, skate, the root path (the walk from EMOVAE_DATA).
emovae_test(foot_contact_test emovae_model)
target_compile_definitions(retarget_test PRIVATE EMOVAE_OTHER_SKELETONS="${PROJECT_SOURCE_DIR}/../shared/datasets/other-skeletons")

# The command line's version, errors that name every bad file, missing inputs named as such.
add_test(NAME CommandLineChecks COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:emovae>)

# The parser fuzz test links its own sanitizer-instrumented copy of the motion sources.
set(EMOVAE_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
list(TRANSFORM EMOVAE_FUZZ_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/host/ OUTPUT_VARIABLE fuzz_sources)
add_executable(motion_fuzz_test motion_fuzz_test.cpp ${fuzz_sources})
target_include_directories(motion_fuzz_test PRIVATE ${PROJECT_SOURCE_DIR} ${GLM_DIR})
target_compile_options(motion_fuzz_test PRIVATE ${EMOVAE_SANITIZE} -O1)
target_link_options(motion_fuzz_test PRIVATE ${EMOVAE_SANITIZE})
target_link_libraries(motion_fuzz_test PRIVATE emovae_data nlohmann_json::nlohmann_json Threads::Threads GTest::gtest_main)
gtest_discover_tests(motion_fuzz_test DISCOVERY_TIMEOUT 60)
emovae_vulkan_test(training_test emovae_model)

# Ctrl-C during `emovae train` saves a checkpoint and exits 0; --resume then finishes the run.
add_test(NAME TrainInterruptedByCtrlCResumes
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/train_interrupt_test.sh $<TARGET_FILE:emovae>)
set_tests_properties(TrainInterruptedByCtrlCResumes PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# A user's own captures on other skeletons, and a new user's mistakes, at the command line.
add_test(NAME OwnSkeletonsAndNewUsersMistakes
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/own_skeleton_test.sh $<TARGET_FILE:emovae> ${PROJECT_SOURCE_DIR}/../shared/datasets/other-skeletons)
set_tests_properties(OwnSkeletonsAndNewUsersMistakes PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# The Blender add-on in headless Blender: installed from the zip, applied to the Mixamo capture, refusals.
foreach(check install apply refusals)
  add_test(NAME BlenderAddon_${check}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/blender_addon_test.sh $<TARGET_FILE:emovae>
                   ${CMAKE_BINARY_DIR}/blender/emovae_blender.zip ${PROJECT_SOURCE_DIR}/../shared/datasets/other-skeletons ${check})
  set_tests_properties(BlenderAddon_${check} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
# The same seed and backend give byte-identical study tables.
add_test(NAME StudyIsReproducible COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/study_reproducible_test.sh $<TARGET_FILE:emovae>)
set_tests_properties(StudyIsReproducible PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
# The temporal model trains, generates, studies, sweeps and is timed from the command line.
add_test(NAME TemporalModelFromTheCommandLine COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/temporal_cli_test.sh $<TARGET_FILE:emovae>)
set_tests_properties(TemporalModelFromTheCommandLine PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
# emovae sweep estimates its time, draws its frontier, and resumes.
add_test(NAME SweepResumes COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:emovae>)
set_tests_properties(SweepResumes PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
# The second data set's subset: counted (labels of another prefix, seven styles); models
# conditioned on its styles train, generate and refuse styles they lack by name.
add_test(NAME SecondDataSetTrainsOnItsStyles COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/second_dataset_test.sh $<TARGET_FILE:emovae>)
set_tests_properties(SecondDataSetTrainsOnItsStyles PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# emovae study and the held-out sweep on it, a few epochs each: tables per style and pictures.
add_test(NAME SecondDataSetStudyAndSweep COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/second_dataset_study_test.sh $<TARGET_FILE:emovae>)
set_tests_properties(SecondDataSetStudyAndSweep PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
# The same sweep as separate job processes (--list-jobs, --job N, --report): the same report.
add_test(NAME SweepAsSeparateJobs COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sweep_jobs_test.sh $<TARGET_FILE:emovae>)
set_tests_properties(SweepAsSeparateJobs PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
emovae_vulkan_test(generation_test emovae_model)
emovae_test(fid_test emovae_eval)
emovae_test(evaluation_test emovae_eval)

# The pages people look at, in headless Chromium (skipped, saying so, where it is not installed).
emovae_test(web_test emovae_eval)
target_include_directories(web_test SYSTEM PRIVATE ${STB_DIR})
target_compile_definitions(web_test PRIVATE EMOVAE_BINARY="$<TARGET_FILE:emovae>")
add_dependencies(web_test emovae)

# The Python package (pytest from Debian's python3-pytest), on both backends, against the
# command line's files; the data set's tests skip, saying so, without EMOVAE_DATA.
add_test(NAME PythonPackage
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -rs ${PROJECT_SOURCE_DIR}/python/tests)
set_tests_properties(PythonPackage PROPERTIES TIMEOUT 600
                     ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;EMOVAE_BINARY=$<TARGET_FILE:emovae>")
