# libFuzzer targets of the parsers that take user input (PIPEFLOW_FUZZ=ON, clang): build them alone,
# `cmake --build build-fuzz --target pipeflow_fuzzers`, and run each on its corpus, corpus/NAME/, with
# its dictionary of field names, NAME.dict (deploy/test.sh runs each for 20 s).

add_custom_target(pipeflow_fuzzers)

# pipeflow_fuzzer(NAME LIBS...): tests/fuzz/NAME.cpp linked with libFuzzer's main.
function(pipeflow_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_dependencies(pipeflow_fuzzers ${name})
endfunction()

pipeflow_fuzzer(fuzz_scene pipeflow_scene)
pipeflow_fuzzer(fuzz_sweep pipeflow_sweep)
pipeflow_fuzzer(fuzz_requests pipeflow_requests)
