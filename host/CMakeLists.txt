add_library(emovae_nn STATIC nn/allocations.cpp nn/backend.cpp nn/cpu_backend.cpp nn/blas.cpp nn/vulkan_backend.cpp nn/philox.cpp nn/thread_pool.cpp)
target_include_directories(emovae_nn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(emovae_nn PUBLIC emovae_compute Eigen3::Eigen Threads::Threads)
# Philox's normal draws must round like the `precise` GLSL twin: no fused multiply-adds.
set_source_files_properties(nn/philox.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# GCC 12 reports uninitialised lanes inside its own AVX-512 intrinsics when Eigen inlines them.
target_compile_options(emovae_nn PUBLIC $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

add_library(emovae_data STATIC data/labels.cpp data/styles.cpp)
target_include_directories(emovae_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
emovae_embed_text(emovae_data data_tables ${PROJECT_SOURCE_DIR}/data/emotions.txt ${PROJECT_SOURCE_DIR}/data/table3.csv)

set(EMOVAE_IO_SOURCES io/atomic_file.cpp io/file_lock.cpp io/input_file.cpp)
add_library(emovae_io STATIC ${EMOVAE_IO_SOURCES})
target_include_directories(emovae_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)

set(EMOVAE_MOTION_SOURCES motion/bvh.cpp motion/features.cpp motion/rotations.cpp motion/kinematics.cpp motion/joint_map.cpp motion/retarget.cpp motion/geometry.cpp motion/foot_contact.cpp motion/dataset.cpp motion/body.cpp)
# The parser fuzz test builds these with sanitizers.
set(EMOVAE_FUZZ_SOURCES ${EMOVAE_MOTION_SOURCES} ${EMOVAE_IO_SOURCES} PARENT_SCOPE)
add_library(emovae_motion STATIC ${EMOVAE_MOTION_SOURCES})
target_include_directories(emovae_motion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/.. ${GLM_DIR})
target_link_libraries(emovae_motion PUBLIC emovae_io emovae_data nlohmann_json::nlohmann_json Threads::Threads)

add_library(emovae_model STATIC model/config.cpp model/parameters.cpp model/mlp.cpp model/critic.cpp model/critic_term.cpp model/vae.cpp
            model/temporal.cpp model/conv_stack.cpp model/style_code.cpp model/generator.cpp run/safetensors.cpp run/checkpoint.cpp run/training_data.cpp run/weak_pairs.cpp run/critic_training.cpp run/trainer.cpp run/generation.cpp run/workloads.cpp run/batch_plan.cpp run/step_timing.cpp run/style_statistics.cpp run/emotion_track.cpp)
target_link_libraries(emovae_model PUBLIC emovae_nn emovae_motion)

add_library(emovae_render STATIC render/figure.cpp render/contact_sheet.cpp render/plot.cpp render/web_page.cpp render/report_page.cpp)
target_link_libraries(emovae_render PUBLIC emovae_motion PkgConfig::Cairo)
emovae_embed_text(emovae_render web_pages ${CMAKE_CURRENT_SOURCE_DIR}/render/web/player.js
                  ${CMAKE_CURRENT_SOURCE_DIR}/render/web/view.html ${CMAKE_CURRENT_SOURCE_DIR}/render/web/survey.html
                  ${CMAKE_CURRENT_SOURCE_DIR}/render/web/report.html)

add_library(emovae_eval STATIC eval/fid.cpp eval/classifier.cpp eval/recognizers.cpp eval/scores.cpp eval/real_clips.cpp
            eval/evaluation.cpp eval/protocol.cpp eval/sweep.cpp eval/survey.cpp eval/report.cpp)
target_link_libraries(emovae_eval PUBLIC emovae_model emovae_render)

add_executable(emovae cli/main.cpp cli/commands.cpp cli/devices_command.cpp cli/dataset_command.cpp cli/train_command.cpp cli/bench_command.cpp cli/generate_command.cpp cli/render_command.cpp cli/study_command.cpp cli/survey_command.cpp)
target_link_libraries(emovae PRIVATE emovae_eval CLI11::CLI11)
target_compile_definitions(emovae PRIVATE EMOVAE_VERSION="${PROJECT_VERSION}")
