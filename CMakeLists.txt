# vkprt: precomputed radiance transfer for dynamic scenes on Vulkan.
# Targets: vkprt_core (the engine, a static library), vkprt (the CLI), vkprt_cpu_tests and vkprt_gpu_tests.
# `cmake --install` puts bin/vkprt and share/vkprt/{spirv,scenes} under the prefix (see "install" below).
cmake_minimum_required(VERSION 3.25)
project(vkprt LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Vulkan 1.3 REQUIRED)
find_package(glfw3 REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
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

# ---- the engine ---------------------------------------------------------------------------------------
add_library(vkprt_core STATIC
  src/core/check.cpp
  src/core/log.cpp
  src/core/file_io.cpp
  src/core/paths.cpp
  src/core/npy.cpp
  src/core/json.cpp
  src/transfer/cache.cpp
  src/math/sh.cpp
  src/math/sh_projection.cpp
  src/math/sh_rotation.cpp
  src/scene/scene.cpp
  src/scene/gltf_load.cpp
  src/scene/probe.cpp
  src/scene/deform.cpp
  src/scene/neighbours.cpp
  src/session/script.cpp
  src/session/update_planner.cpp
  src/session/change_set.cpp
  src/session/session.cpp
  src/session/bench.cpp
  src/bvh/blas_build.cpp
  src/bvh/tlas_build.cpp
  src/bvh/traverse_cpu.cpp
  src/bvh/convexity.cpp
  src/render/image_io.cpp
  src/render/camera.cpp
  src/render/renderer.cpp
  src/render/sh_project_pass.cpp
  src/render/converge_filter.cpp
  src/transfer/transfer.cpp
  src/transfer/direction_set.cpp
  src/transfer/transfer_cpu.cpp
  src/transfer/transfer_pass.cpp
  src/transfer/bake.cpp
  src/schedule/scheduler.cpp
  src/vk/context.cpp
  src/vk/resources.cpp
  src/vk/pipeline.cpp
  src/app/cli.cpp
  src/app/commands.cpp
  src/viewer/window.cpp
  src/viewer/swapchain.cpp
  src/viewer/interaction.cpp
  src/viewer/controls.cpp
  src/viewer/presenter.cpp
  src/viewer/hud.cpp
  src/viewer/viewer.cpp)
target_include_directories(vkprt_core PUBLIC src shaders)
target_compile_definitions(vkprt_core PUBLIC
  PRT_SPIRV_DIR="${PRT_SPIRV_DIR}" PRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
target_compile_options(vkprt_core PRIVATE -Wall -Wextra -Wno-missing-field-initializers -Werror=return-type)
target_compile_options(vkprt_core PUBLIC -ffp-contract=off) # no FMA fusion: C++ matches GLSL `precise` (shared/ray_intersect.h)
target_link_libraries(vkprt_core PUBLIC Vulkan::Vulkan glm::glm TinyGLTF::TinyGLTF OpenEXR::OpenEXR
  Threads::Threads glfw PkgConfig::IMGUI)
add_dependencies(vkprt_core vkprt_shaders)

add_executable(vkprt src/app/main.cpp)
target_link_libraries(vkprt PRIVATE vkprt_core)
target_compile_options(vkprt PRIVATE -Wall -Wextra -Werror=return-type)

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
set_property(SOURCE src/core/paths.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  PRT_BINARY_DIR="${PROJECT_BINARY_DIR}" PRT_DATA_FROM_BIN="${PRT_DATA_FROM_BIN}")
install(TARGETS vkprt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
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
