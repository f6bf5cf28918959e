# vkprt: precomputed radiance transfer for dynamic scenes on Vulkan.
# Targets: prt_<folder> (one static library per folder of src/), vkprt_core (all of them), vkprt (the CLI: a launcher
# and libvkprt-cli.so), vkprt_cpu_tests and vkprt_gpu_tests.
# `cmake --install` puts bin/vkprt, lib/vkprt/libvkprt-cli.so and share/vkprt/{spirv,scenes} under the prefix (see "install" below).
cmake_minimum_required(VERSION 3.25)
project(vkprt LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent everywhere: the engine's static libraries go into libvkprt-cli.so (see "the CLI" below).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# `make test-asan`: every target built with AddressSanitizer and UndefinedBehaviorSanitizer (any finding
# aborts; suppressions for the uninstrumented driver in tools/sanitizers/).
option(PRT_SANITIZE "build with -fsanitize=address,undefined" OFF)
if(PRT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(PRT_SANITIZE=1)
endif()
# tools/fuzz: the libFuzzer targets of tests/fuzz/ (clang only), everything they link instrumented for coverage
# and built with AddressSanitizer and UndefinedBehaviorSanitizer. Build only the fuzz_* targets in such a tree.
option(PRT_FUZZ "build tests/fuzz as libFuzzer targets (clang)" OFF)
if(PRT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PRT_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++-14); tools/fuzz configures it")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Vulkan 1.3 REQUIRED)
find_package(glfw3 REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(draco CONFIG REQUIRED)         # KHR_draco_mesh_compression (libdraco-dev); libdraco.so exports a
                                            # tinygltf of its own: link libtinygltf before it, so that ours wins
find_package(meshoptimizer CONFIG REQUIRED) # EXT_meshopt_compression (libmeshoptimizer-dev)
find_package(nlohmann_json CONFIG REQUIRED) # meshopt's fallback buffers rewritten before tinygltf parses them
find_package(OpenEXR REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui) # Debian's libimgui-dev: the core with its backends
find_program(GLSLANG glslangValidator REQUIRED)

# ---- shaders: GLSL -> SPIR-V at build time, one command per source, with depfiles -----------------------
set(PRT_SPIRV_DIR ${PROJECT_BINARY_DIR}/spirv)
file(MAKE_DIRECTORY ${PRT_SPIRV_DIR})

function(prt_add_shaders target)
  set(outputs)
  foreach(src ${ARGN})
    get_filename_component(name ${src} NAME)
    set(spv ${PRT_SPIRV_DIR}/${name}.spv)
    add_custom_command(OUTPUT ${spv}
      COMMAND ${GLSLANG} --quiet -V --target-env vulkan1.3 -I${PROJECT_SOURCE_DIR}/shaders
              --depfile ${spv}.d -o ${spv} ${PROJECT_SOURCE_DIR}/${src}
      DEPENDS ${PROJECT_SOURCE_DIR}/${src} DEPFILE ${spv}.d
      COMMENT "glslang ${src}" VERBATIM)
    list(APPEND outputs ${spv})
  endforeach()
  add_custom_target(${target} ALL DEPENDS ${outputs})
  set(${target}_SPIRV ${outputs} PARENT_SCOPE)
endfunction()

prt_add_shaders(vkprt_shaders
  shaders/sh_shade.vert
  shaders/sh_shade.frag
  shaders/prt_shade.vert
  shaders/prt_textured.vert
  shaders/prt_textured.frag
  shaders/background.vert
  shaders/background.frag
  compute/tonemap.comp
  compute/prt_radiance.comp
  compute/sh_project_rows.comp
  compute/sh_project_combine.comp
  compute/sh_project_texels.comp
  compute/sh_project_reduce.comp
  compute/transfer_batch.comp
  compute/converge_filter.comp)

# ---- the version: the commit this tree was configured from, refreshed when HEAD moves ---------------------
find_package(Git QUIET)
set(PRT_COMMIT unknown)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
  if(NOT failed AND commit)
    set(PRT_COMMIT ${commit})
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --symbolic-full-name HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    OUTPUT_VARIABLE ref OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    foreach(name HEAD ${ref} packed-refs)
      execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --path-format=absolute --git-path ${name}
                      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE path OUTPUT_STRIP_TRAILING_WHITESPACE
                      ERROR_QUIET)
      if(path AND EXISTS ${path})
        set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
      endif()
    endforeach()
  endif()
endif()
configure_file(cmake/version.cpp.in ${PROJECT_BINARY_DIR}/generated/version.cpp @ONLY)

# ---- the engine: one static library per folder of src/, linked in the layers' order -----------------------
# A folder's code may include only its own headers, shaders/shared/ and the folders listed as its layers below
# (with theirs): cmake/check_layers.cmake checks every #include before anything compiles, so an include that
# runs back up fails the build, and each library links only what lies below it.
set(PRT_LAYERS core image vk math scene bvh schedule transfer render session viewer app)
set(PRT_LAYER_core )
set(PRT_LAYER_image core)
set(PRT_LAYER_vk core)
set(PRT_LAYER_math core)
set(PRT_LAYER_scene core image math)
set(PRT_LAYER_bvh core scene)
set(PRT_LAYER_schedule core vk)
set(PRT_LAYER_transfer core math scene bvh vk)
set(PRT_LAYER_render core image vk math scene schedule transfer)
set(PRT_LAYER_session core image vk math scene bvh schedule transfer render)
set(PRT_LAYER_viewer core image vk math scene bvh schedule transfer render session)
set(PRT_LAYER_app core image vk math scene bvh schedule transfer render session viewer)
set(PRT_LAYER_ARGS)
foreach(layer ${PRT_LAYERS})
  list(JOIN PRT_LAYER_${layer} "," below)
  list(APPEND PRT_LAYER_ARGS "-DPRT_LAYER_${layer}=${below}")
endforeach()
file(GLOB_RECURSE PRT_LAYER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.h ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/layers.stamp
  COMMAND ${CMAKE_COMMAND} "-DPRT_LAYERS=${PRT_LAYERS}" ${PRT_LAYER_ARGS} -DPRT_SRC=${PROJECT_SOURCE_DIR}/src
          -DPRT_STAMP=${PROJECT_BINARY_DIR}/layers.stamp -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  DEPENDS ${PRT_LAYER_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking that every #include in src/ stays within its layers" VERBATIM)
add_custom_target(vkprt_layers DEPENDS ${PROJECT_BINARY_DIR}/layers.stamp)

add_library(prt_core STATIC
  src/core/check.cpp
  src/core/log.cpp
  src/core/file_io.cpp
  src/core/paths.cpp
  ${PROJECT_BINARY_DIR}/generated/version.cpp
  src/core/npy.cpp
  src/core/json.cpp
  src/core/fault.cpp)
add_library(prt_image STATIC
  src/image/image_io.cpp)
add_library(prt_vk STATIC
  src/vk/context.cpp
  src/vk/resources.cpp
  src/vk/pipeline.cpp)
add_library(prt_math STATIC
  src/math/sh.cpp
  src/math/sh_projection.cpp
  src/math/sh_rotation.cpp)
add_library(prt_scene STATIC
  src/scene/probe_projection.cpp
  src/scene/scene.cpp
  src/scene/gltf_load.cpp
  src/scene/gltf_decompress.cpp
  src/scene/probe.cpp
  src/scene/deform.cpp
  src/scene/neighbours.cpp)
add_library(prt_bvh STATIC
  src/bvh/blas_build.cpp
  src/bvh/tlas_build.cpp
  src/bvh/traverse_cpu.cpp
  src/bvh/convexity.cpp
  src/bvh/alpha_mask.cpp)
add_library(prt_schedule STATIC
  src/schedule/scheduler.cpp)
add_library(prt_transfer STATIC
  src/transfer/cache.cpp
  src/transfer/transfer.cpp
  src/transfer/direction_set.cpp
  src/transfer/transfer_cpu.cpp
  src/transfer/transfer_pass.cpp
  src/transfer/chunk_sizer.cpp
  src/transfer/bake.cpp)
add_library(prt_render STATIC
  src/render/camera.cpp
  src/render/renderer.cpp
  src/render/sh_project_pass.cpp
  src/render/converge_filter.cpp)
add_library(prt_session STATIC
  src/session/script.cpp
  src/session/update_planner.cpp
  src/session/change_set.cpp
  src/session/session.cpp
  src/session/runner.cpp
  src/session/bench.cpp)
add_library(prt_viewer STATIC
  src/viewer/window.cpp
  src/viewer/swapchain.cpp
  src/viewer/interaction.cpp
  src/viewer/controls.cpp
  src/viewer/presenter.cpp
  src/viewer/hud.cpp
  src/viewer/viewer.cpp)
add_library(prt_app STATIC
  src/app/cli.cpp
  src/app/commands.cpp
  src/app/command_common.cpp
  src/app/bake_progress.cpp
  src/app/option_groups.cpp
  src/app/bake_command.cpp
  src/app/render_command.cpp
  src/app/bench_command.cpp
  src/app/view_command.cpp
  src/app/demo_command.cpp
  src/app/sh_command.cpp
  src/app/devices_command.cpp
  src/app/cache_command.cpp)
foreach(layer ${PRT_LAYERS})
  target_include_directories(prt_${layer} PUBLIC src shaders)
  target_compile_definitions(prt_${layer} PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
  target_compile_options(prt_${layer} PRIVATE -Wall -Wextra -Wno-missing-field-initializers -Werror=return-type)
  target_compile_options(prt_${layer} PUBLIC -ffp-contract=off) # no FMA fusion: C++ matches GLSL `precise`
                                                                # (shared/ray_intersect.h)
  foreach(below ${PRT_LAYER_${layer}})
    target_link_libraries(prt_${layer} PUBLIC prt_${below})
  endforeach()
  add_dependencies(prt_${layer} vkprt_layers vkprt_shaders)
endforeach()
target_compile_definitions(prt_core PUBLIC PRT_SPIRV_DIR="${PRT_SPIRV_DIR}" PRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(prt_core PUBLIC glm::glm Threads::Threads)
target_link_libraries(prt_image PUBLIC OpenEXR::OpenEXR OpenEXR::OpenEXRCore) # Core: the header check before the C++ reader
target_link_libraries(prt_vk PUBLIC Vulkan::Vulkan)
target_link_libraries(prt_scene PUBLIC TinyGLTF::TinyGLTF PRIVATE TinyGLTF::TinyGLTF draco::draco meshoptimizer::meshoptimizer
  nlohmann_json::nlohmann_json)
target_link_libraries(prt_viewer PUBLIC glfw PkgConfig::IMGUI)
# The whole engine, for the CLI, the tests and the tools.
add_library(vkprt_core INTERFACE)
target_link_libraries(vkprt_core INTERFACE prt_app)

# ---- the CLI: vkprt, a launcher that links no Vulkan (src/app/launcher.cpp), and the program it loads once the
# Vulkan loader is there, libvkprt-cli.so (beside it; <prefix>/lib/vkprt/ when installed). The engine's symbols
# stay inside the library (--exclude-libs): it exports vkprt_main alone.
add_library(vkprt_cli SHARED src/app/main.cpp)
set_target_properties(vkprt_cli PROPERTIES OUTPUT_NAME vkprt-cli PREFIX lib LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(vkprt_cli PRIVATE vkprt_core)
target_link_options(vkprt_cli PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
target_compile_options(vkprt_cli PRIVATE -Wall -Wextra -Werror=return-type)
add_executable(vkprt src/app/launcher.cpp)
target_link_libraries(vkprt PRIVATE prt_core ${CMAKE_DL_LIBS}) # prt_core: the messages (no Vulkan)
target_compile_options(vkprt PRIVATE -Wall -Wextra -Werror=return-type)
add_dependencies(vkprt vkprt_cli)

# ---- install: <prefix>/bin/vkprt, <prefix>/share/vkprt/spirv (the product's SPIR-V, not the tests'),
# <prefix>/share/vkprt/scenes (the bundled scenes, probes and scripts with their licences; not renders/).
# A binary outside the build tree finds them from its own folder (src/core/paths.h), so the prefix can move.
include(GNUInstallDirs)
set(PRT_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/vkprt)
foreach(dir CMAKE_INSTALL_BINDIR PRT_INSTALL_DATADIR)
  if(IS_ABSOLUTE "${${dir}}")
    message(FATAL_ERROR "${dir} is ${${dir}}: it must be relative to the prefix, which vkprt finds at run time")
  endif()
endforeach()
file(RELATIVE_PATH PRT_DATA_FROM_BIN /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${PRT_INSTALL_DATADIR})
set(PRT_INSTALL_LIBDIR lib/vkprt) # libvkprt-cli.so (not CMAKE_INSTALL_LIBDIR: the launcher finds it from bin/)
file(RELATIVE_PATH PRT_LIB_FROM_BIN /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${PRT_INSTALL_LIBDIR})
target_compile_definitions(vkprt PRIVATE PRT_LIB_FROM_BIN="${PRT_LIB_FROM_BIN}")
set_property(SOURCE src/core/paths.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  PRT_BINARY_DIR="${PROJECT_BINARY_DIR}" PRT_DATA_FROM_BIN="${PRT_DATA_FROM_BIN}")
install(TARGETS vkprt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS vkprt_cli LIBRARY DESTINATION ${PRT_INSTALL_LIBDIR})
install(FILES ${vkprt_shaders_SPIRV} DESTINATION ${PRT_INSTALL_DATADIR}/spirv)
install(DIRECTORY scenes/ DESTINATION ${PRT_INSTALL_DATADIR}/scenes PATTERN renders EXCLUDE)

# ---- tests --------------------------------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# ---- benchmarks (tools/) ------------------------------------------------------------------------------
add_executable(bench_sh tools/bench_sh.cpp)
target_link_libraries(bench_sh PRIVATE vkprt_core)
set_target_properties(bench_sh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
add_executable(bench_bvh tools/bench_bvh.cpp)
target_link_libraries(bench_bvh PRIVATE vkprt_core)
set_target_properties(bench_bvh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
