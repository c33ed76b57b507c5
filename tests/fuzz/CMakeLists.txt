# libFuzzer targets for every parser of outside input (XRL_FUZZ=ON, clang only). Each target is
# also a ctest (label "fuzz") that runs it for XRL_FUZZ_SECONDS from its seed corpus in corpus/;
# a crash, a broken invariant (abort), a leak or a sanitizer report fails it. bench/fuzz.sh runs
# them longer.
set(XRL_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz target runs under ctest")

function(xrl_add_fuzzer name)
  cmake_parse_arguments(ARG "" "ENCODE" "LIBS" ${ARGN})
  add_executable(${name}_fuzz ${name}_fuzz.cc)
  target_include_directories(${name}_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name}_fuzz PRIVATE ${ARG_LIBS} xrl_build_flags)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:${name}_fuzz>
      ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_BINARY_DIR}/work/${name}
      ${XRL_FUZZ_SECONDS} "${ARG_ENCODE}" ${PROJECT_SOURCE_DIR}/proto)
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

xrl_add_fuzzer(dataset_csv LIBS xrl_core)
xrl_add_fuzzer(saved_json LIBS xrl_core)
xrl_add_fuzzer(report_bundle LIBS xrl_client_lib)
# Seeds are text-format JobSpecs (readable in review), encoded to bytes by protoc before the run.
xrl_add_fuzzer(job_spec ENCODE xrl.v1.JobSpec LIBS xrl_server_lib)
xrl_add_fuzzer(onnx_import LIBS xrl_export)
xrl_add_fuzzer(replay_record LIBS xrl_client_lib)
