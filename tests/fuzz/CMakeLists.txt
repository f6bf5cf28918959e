# Fuzz targets (fuzz_common.h says what each checks). Two builds of the same sources:
#  - PRT_FUZZ on (clang; tools/fuzz configures it in build-fuzz): libFuzzer binaries, everything instrumented
#    with ASan and UBSan;
#  - otherwise: each target with replay_main.cpp, and a ctest test fuzz_replay_<target> that runs the committed
#    seeds (corpus/<target>/: make_seeds.cpp's files and, for cache, cli and exr, the fuzzer's corpus merged with
#    -merge=1, hash-named), the bundled files the target reads, and every past finding (regressions/<target>/)
#    through it.
set(PRT_FUZZ_TARGETS gltf hdr exr cache script cli)
set(PRT_FUZZ_LIB_gltf prt_scene)
set(PRT_FUZZ_LIB_hdr prt_scene)
set(PRT_FUZZ_LIB_exr prt_scene)
set(PRT_FUZZ_LIB_cache prt_transfer)
set(PRT_FUZZ_LIB_script prt_session)
set(PRT_FUZZ_LIB_cli prt_app)
# The bundled files a target's replay also runs (tools/fuzz seeds the fuzzer with them too).
set(PRT_FUZZ_BUNDLED_gltf ${PROJECT_SOURCE_DIR}/scenes/sphere_cube.gltf ${PROJECT_SOURCE_DIR}/scenes/chess_set/chess_set.gltf
  ${PROJECT_SOURCE_DIR}/scenes/chess/chess.gltf)
set(PRT_FUZZ_BUNDLED_hdr ${PROJECT_SOURCE_DIR}/scenes/probes/venice_sunset_1k.hdr)
set(PRT_FUZZ_BUNDLED_script ${PROJECT_SOURCE_DIR}/scenes/scripts)

foreach(t ${PRT_FUZZ_TARGETS})
  if(PRT_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${t} fuzz_${t}.cpp replay_main.cpp)
    add_test(NAME fuzz_replay_${t} COMMAND fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
      ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t} ${PRT_FUZZ_BUNDLED_${t}})
    set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
  target_link_libraries(fuzz_${t} PRIVATE ${PRT_FUZZ_LIB_${t}})
  target_compile_definitions(fuzz_${t} PRIVATE PRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests) # gltf_builder.h: scratchDir
  target_compile_options(fuzz_${t} PRIVATE -Wall -Wextra)
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()

# The crafted seeds in corpus/ (written once by this tool and committed; rerun it to make them again:
# build/fuzz/make_fuzz_seeds tests/fuzz/corpus).
if(NOT PRT_FUZZ)
  add_executable(make_fuzz_seeds make_seeds.cpp)
  target_link_libraries(make_fuzz_seeds PRIVATE prt_transfer)
  target_include_directories(make_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  set_target_properties(make_fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endif()
