# Tests: cpu/ needs no Vulkan; gpu/ runs on a Vulkan device (lavapipe in CI) with validation on;
# cli/ runs the vkprt binary and checks exit codes and messages (install: the installed one, run from elsewhere).
find_package(GTest REQUIRED)
include(GoogleTest)

# The independent reference tracer (Embree; tests and benchmarks only, never linked into vkprt).
find_package(embree 3 REQUIRED CONFIG)
add_library(vkprt_reference STATIC reference/reference_tracer.cpp)
target_include_directories(vkprt_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vkprt_reference PUBLIC vkprt_core embree)
target_compile_options(vkprt_reference PRIVATE -Wall -Wextra)

add_executable(vkprt_cpu_tests
  cpu/gltf_test.cpp cpu/gltf_authored_test.cpp
  cpu/probe_test.cpp
  cpu/image_io_test.cpp
  cpu/sh_test.cpp
  cpu/sh_rotation_test.cpp cpu/reference_data.cpp
  cpu/camera_test.cpp
  cpu/cli_parse_test.cpp
  cpu/bvh_test.cpp
  cpu/bake_test.cpp
  cpu/json_test.cpp cpu/deform_test.cpp cpu/script_test.cpp cpu/scene_test.cpp
  cpu/cache_test.cpp cpu/npy_test.cpp cpu/interaction_test.cpp cpu/controls_test.cpp
  cpu/chunk_sizer_test.cpp cpu/update_planner_test.cpp cpu/change_set_test.cpp cpu/runner_test.cpp
  cpu/reference_tracer_test.cpp cpu/direction_set_test.cpp cpu/neighbours_test.cpp cpu/cutout_test.cpp
  cpu/spirv_test.cpp)
target_link_libraries(vkprt_cpu_tests PRIVATE vkprt_core vkprt_reference GTest::gtest_main
  TinyGLTF::TinyGLTF draco::draco meshoptimizer::meshoptimizer) # the compressed-glTF tests encode their files
                                                                # (tinygltf first: see draco in ../CMakeLists.txt)
target_include_directories(vkprt_cpu_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}) # skip_rule.h
target_compile_definitions(vkprt_cpu_tests PRIVATE PRT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(vkprt_cpu_tests PROPERTIES LABELS cpu DISCOVERY_TIMEOUT 60)

add_executable(vkprt_gpu_tests
  gpu/gpu_fixture.cpp
  gpu/validation_test.cpp
  gpu/layout_test.cpp
  gpu/render_test.cpp gpu/authored_render_test.cpp
  gpu/render_reference_test.cpp gpu/prt_reference.cpp
  gpu/sh_project_test.cpp
  gpu/transfer_test.cpp
  gpu/long_bake_test.cpp
  gpu/session_test.cpp
  gpu/converge_filter_test.cpp
  gpu/reference_test.cpp
  cpu/reference_data.cpp)
target_link_libraries(vkprt_gpu_tests PRIVATE vkprt_core vkprt_reference GTest::gtest)
target_include_directories(vkprt_gpu_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(vkprt_gpu_tests PRIVATE PRT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(vkprt_gpu_tests PROPERTIES LABELS gpu DISCOVERY_TIMEOUT 60)

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:vkprt>
  ${PROJECT_SOURCE_DIR})
set_tests_properties(cli PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME cache COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cache_test.sh $<TARGET_FILE:vkprt>
  ${PROJECT_SOURCE_DIR})
set_tests_properties(cache PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME json_paths COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/json_paths_test.sh $<TARGET_FILE:vkprt>
  ${PROJECT_SOURCE_DIR})
set_tests_properties(json_paths PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fault_test.sh $<TARGET_FILE:vkprt>
  ${PROJECT_SOURCE_DIR})
set_tests_properties(faults PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME long_bake COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/long_bake_test.sh $<TARGET_FILE:vkprt>
  ${PROJECT_SOURCE_DIR})
set_tests_properties(long_bake PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME bench COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_test.sh $<TARGET_FILE:vkprt>
  ${PROJECT_SOURCE_DIR})
set_tests_properties(bench PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME viewer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/viewer_test.sh $<TARGET_FILE:vkprt>
  ${PROJECT_SOURCE_DIR})
set_tests_properties(viewer PROPERTIES LABELS cli TIMEOUT 600)
add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/install_test.sh ${CMAKE_COMMAND}
  $<TARGET_FILE:vkprt> ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install PROPERTIES LABELS cli TIMEOUT 600)
add_test(NAME plot_bench COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/plot_bench_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(plot_bench PROPERTIES LABELS cli TIMEOUT 120)
add_test(NAME chess_board COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/chess_board_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(chess_board PROPERTIES LABELS cli TIMEOUT 300)

prt_add_shaders(vkprt_test_shaders
  tests/gpu/shaders/layout_echo.comp
  tests/gpu/shaders/sh_eval.comp)
add_dependencies(vkprt_gpu_tests vkprt_test_shaders)

# The ray-tracing yardstick: plain Embree on vkprt's rays (tools/bench_bake.py prints vkprt's ratio to it).
add_executable(bench_embree ${PROJECT_SOURCE_DIR}/tools/bench_embree.cpp)
target_link_libraries(bench_embree PRIVATE vkprt_core embree)
set_target_properties(bench_embree PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
# The contact rule's bias on authored meshes: vkprt against the reference with and without the rule.
add_executable(accuracy ${PROJECT_SOURCE_DIR}/tools/accuracy.cpp)
target_link_libraries(accuracy PRIVATE vkprt_core vkprt_reference)
set_target_properties(accuracy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
add_subdirectory(fuzz)
