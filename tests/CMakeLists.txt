find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# One gtest binary per area; the file list is explicit.
function(xrl_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    XRL_TESTDATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/testdata")
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main nlohmann_json::nlohmann_json
    xrl_build_flags)
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

xrl_add_test(core_envs_test LABEL unit
  SOURCES
    core/envs/env_test.cc
    core/envs/golden_replay_test.cc
    core/envs/registry_test.cc
    core/envs/vector_env_test.cc
    core/random/mt19937_test.cc
    core/random/pcg64_test.cc
    core/random/sklearn_rand_r_test.cc
  LIBS xrl_core)

xrl_add_test(core_rl_test LABEL unit
  SOURCES
    core/eval/evaluate_test.cc
    core/nn/adam_test.cc
    core/nn/mlp_test.cc
    core/rl/gae_test.cc
    core/rl/gaussian_ppo_trainer_test.cc
    core/rl/gaussian_test.cc
    core/rl/minibatches_test.cc
    core/rl/ppo_config_test.cc
    core/rl/ppo_loss_test.cc
    core/rl/ppo_teacher_base_test.cc
    core/rl/ppo_trainer_test.cc
    core/rl/rollout_buffer_test.cc
    core/rl/running_stats_test.cc
    core/rl/train_checkpoint_test.cc
  LIBS xrl_core)

xrl_add_test(core_students_test LABEL unit
  SOURCES
    core/data/collector_test.cc
    core/data/dataset_io_test.cc
    core/data/dataset_test.cc
    core/eval/continuous_fidelity_test.cc
    core/eval/eval_summary_test.cc
    core/eval/fidelity_test.cc
    core/explain/counterfactual_test.cc
    core/explain/decision_explanation_test.cc
    core/explain/regions_test.cc
    core/explain/tree_export_test.cc
    core/students/cart_reference_test.cc
    core/students/cart_test.cc
    core/students/feature_order_test.cc
    core/students/impurity_test.cc
    core/students/linear_regression_test.cc
    core/students/logistic_regression_test.cc
    core/students/oblique_tree_test.cc
    core/students/policy_file_test.cc
    core/students/regression_reference_test.cc
    core/students/sklearn_ties_test.cc
    core/students/split_sort_test.cc
    core/students/tree_test.cc
    core/util/json_parse_test.cc
    core/util/json_reader_test.cc
    core/util/quote_test.cc
  LIBS xrl_core)

# The committed scikit-learn fixtures are what Debian's numpy 1.24 / scikit-learn 1.2 produce:
# each generator is rerun and its output compared byte for byte with the file in the tree.
foreach(fixture
    "golden/make_sklearn_rng_vectors.py;golden/sklearn_rng_vectors.json"
    "sklearn_ties/make_sklearn_ties.py;sklearn_ties/sklearn_ties.json")
  list(GET fixture 0 script)
  list(GET fixture 1 json)
  get_filename_component(name ${json} NAME_WE)
  add_test(NAME core_students.fixture_${name}_is_current
    COMMAND sh -c "/usr/bin/python3 \"$1\" | cmp - \"$2\"" sh
      ${CMAKE_CURRENT_SOURCE_DIR}/testdata/${script} ${CMAKE_CURRENT_SOURCE_DIR}/testdata/${json})
  set_tests_properties(core_students.fixture_${name}_is_current PROPERTIES LABELS unit TIMEOUT 120)
endforeach()

xrl_add_test(core_imitation_test LABEL unit
  SOURCES
    core/imitation/action_values_test.cc
    core/imitation/dagger_checkpoint_test.cc
    core/imitation/dagger_test.cc
  LIBS xrl_core)

xrl_add_test(core_tune_test LABEL unit
  SOURCES
    core/tune/best_start_test.cc
    core/tune/cmaes_test.cc
    core/tune/exhaustive_depth2_test.cc
    core/tune/mountain_car_bound_test.cc
    core/tune/tune_tree_test.cc
  LIBS xrl_core)

xrl_add_test(core_export_test LABEL unit
  SOURCES
    core/export/c_export_test.cc
    core/export/float32_threshold_test.cc
    core/export/onnx_continuous_policy_test.cc
    core/export/onnx_export_test.cc
    core/export/onnx_graph_test.cc
    core/export/onnx_ops_test.cc
    core/export/onnx_policy_test.cc
    core/export/onnx_teacher_graph_test.cc
    core/export/report_exports_test.cc
    core/export/teacher_export_test.cc
    core/report/report_fixtures.cc
  LIBS xrl_export GTest::gmock)

# The ONNX and C exports checked by code that shares nothing with xrl: Debian's onnx 1.12 checker,
# a numpy evaluator of the ai.onnx.ml classifiers and the system C compiler, against xrl's labels
# from this helper. /usr/bin/python3 explicitly: Debian's python3-onnx and python3-numpy live there.
add_executable(xrl_export_check core/export/export_check_main.cc)
target_include_directories(xrl_export_check PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(xrl_export_check PRIVATE xrl_export xrl_build_flags)
add_test(NAME core_export.onnx_c_independent
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/core/export/onnx_c_independent_test.py
    $<TARGET_FILE:xrl_export_check> ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
set_tests_properties(core_export.onnx_c_independent PROPERTIES LABELS unit TIMEOUT 300)
# ONNX teachers built with onnx.helper (not by xrl): xrl's imported actions against numpy's.
add_test(NAME core_export.onnx_teacher_independent
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/core/export/onnx_teacher_independent_test.py
    $<TARGET_FILE:xrl_export_check>)
set_tests_properties(core_export.onnx_teacher_independent PROPERTIES LABELS unit TIMEOUT 120)
# Real torch.onnx.export files of Stable-Baselines3-shaped policies (Debian's python3-torch),
# opsets 11/13/17, discrete and continuous: xrl's actions against the PyTorch module's.
add_test(NAME core_export.onnx_torch_export
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/core/export/onnx_torch_export_test.py
    $<TARGET_FILE:xrl_export_check>)
set_tests_properties(core_export.onnx_torch_export PROPERTIES LABELS unit TIMEOUT 600)

xrl_add_test(core_report_test LABEL unit
  SOURCES
    core/report/agent_selection_test.cc
    core/report/charts_test.cc
    core/report/continuous_report_test.cc
    core/report/html_test.cc
    core/report/paper_reference_test.cc
    core/report/policy_map_test.cc
    core/report/report_builder_test.cc
    core/report/report_fixtures.cc
    core/report/report_input_test.cc
    core/report/report_page_test.cc
    core/report/report_plan_test.cc
    core/util/base64_subprocess_test.cc
  LIBS xrl_core)

xrl_add_test(server_test LABEL unit
  SOURCES
    server/admission_test.cc
    server/artifact_service_test.cc
    server/csv_row_counter_test.cc
    server/data_dir_check_test.cc
    server/data_dir_lock_test.cc
    server/environment_service_test.cc
    server/job_kind_id_test.cc
    server/job_manager_test.cc
    server/job_service_test.cc
    server/job_store_conformance_test.cc
    server/jobs/child_jobs_test.cc
    server/jobs/collect_test.cc
    server/jobs/distill_test.cc
    server/jobs/evaluate_test.cc
    server/jobs/job_chain_test.cc
    server/jobs/train_test.cc
    server/jobs/upload_test.cc
    server/local_artifact_store_test.cc
    server/pipeline_test.cc
    server/proto_convert_test.cc
    server/rules_export_test.cc
    server/scratch_dir_test.cc
    server/session_manager_test.cc
    server/sqlite_job_store_test.cc
    server/status_mapping_test.cc
  LIBS xrl_server_lib xrl_client_lib GTest::gmock)

# Environments served by another process (server/remote_env.h) against an in-process provider.
xrl_add_test(server_remote_env_test LABEL unit
  SOURCES server/remote_env_test.cc
  LIBS xrl_server_lib)

# PostgreSQL for the shared-store tests: one throw-away server per build tree (its socket under
# /tmp, which the postgres user can enter), started before the first test that needs it and
# stopped after the last (ctest adds the two to any selection, e.g. -L unit).
string(MD5 xrl_pg_hash "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${xrl_pg_hash}" 0 10 xrl_pg_hash)
set(XRL_TEST_PG_DIR "/tmp/xrl-pg-${xrl_pg_hash}")
add_test(NAME pg.start
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pg/pg_server.sh start ${XRL_TEST_PG_DIR})
add_test(NAME pg.stop
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pg/pg_server.sh stop ${XRL_TEST_PG_DIR})
set_tests_properties(pg.start PROPERTIES FIXTURES_SETUP pg LABELS "unit;integration" TIMEOUT 120)
set_tests_properties(pg.stop PROPERTIES FIXTURES_CLEANUP pg LABELS "unit;integration" TIMEOUT 120)

add_executable(server_pg_test server/pg_job_store_test.cc server/job_store_conformance_test.cc)
target_include_directories(server_pg_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(server_pg_test PRIVATE xrl_server_lib GTest::gmock GTest::gtest_main
  xrl_build_flags)
gtest_discover_tests(server_pg_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit
  FIXTURES_REQUIRED pg ENVIRONMENT "XRL_TEST_PG_HOST=${XRL_TEST_PG_DIR}/sock")

xrl_add_test(server_metrics_test LABEL unit
  SOURCES
    server/metrics/prometheus_text_test.cc
    server/metrics/server_metrics_test.cc
  LIBS xrl_metrics_lib GTest::gmock)

xrl_add_test(server_http_test LABEL unit
  SOURCES
    server/http/curve_recorder_test.cc
    server/http/dashboard_api_test.cc
  LIBS xrl_http_lib xrl_server_lib GTest::gmock)

xrl_add_test(client_test LABEL unit
  SOURCES
    client/flag_terms_test.cc
    client/job_pages_test.cc
    client/job_printer_test.cc
    client/json_writer_test.cc
    client/ppo_config_help_test.cc
    client/region_query_test.cc
    client/replay_test.cc
    client/report_bundle_test.cc
    client/seed_flag_test.cc
    client/spec_builders_test.cc
    client/tune_flags_test.cc
  LIBS xrl_client_lib xrl_core)

# End to end: the real xrld on an ephemeral port, driven by the real xrlctl.
add_test(NAME integration.xrld_xrlctl
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/xrld_xrlctl_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
set_tests_properties(integration.xrld_xrlctl PROPERTIES LABELS integration TIMEOUT 300)

add_test(NAME integration.cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/cli_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
set_tests_properties(integration.cli PROPERTIES LABELS integration TIMEOUT 300)

add_test(NAME integration.jobs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/jobs_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
set_tests_properties(integration.jobs PROPERTIES LABELS integration TIMEOUT 300)

# Oblique-tree students: distill, rules, explain, evaluate and the refusals (issue 27).
add_test(NAME integration.oblique
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/oblique_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
set_tests_properties(integration.oblique PROPERTIES LABELS integration TIMEOUT 300)

add_test(NAME integration.hardening
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/hardening_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
set_tests_properties(integration.hardening PROPERTIES LABELS integration TIMEOUT 300)

# Issue 25's probe: data-dir lock, cancel across SIGKILL, upload rows, streams, slowloris.
add_test(NAME integration.hostile
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/hostile_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
set_tests_properties(integration.hostile PROPERTIES LABELS integration TIMEOUT 300)

add_test(NAME integration.onnx_teacher
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/onnx_teacher_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl>)
set_tests_properties(integration.onnx_teacher PROPERTIES LABELS integration TIMEOUT 240)
# The same for a continuous-action (Pendulum-v1) teacher in the shape of SB3's export.
add_test(NAME integration.onnx_continuous_teacher
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/onnx_continuous_teacher_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl>)
set_tests_properties(integration.onnx_continuous_teacher PROPERTIES LABELS integration TIMEOUT 240)

# SIGKILLs during training: the resumed job's model is byte-identical to an uninterrupted run's.
add_test(NAME integration.resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/resume_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl>)
set_tests_properties(integration.resume PROPERTIES LABELS integration TIMEOUT 600)

# Three replicas on a real PostgreSQL of its own (it kills and restarts the database).
add_test(NAME integration.replicas
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/replicas_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_CURRENT_SOURCE_DIR}/pg/pg_server.sh)
set_tests_properties(integration.replicas PROPERTIES LABELS integration TIMEOUT 600)

add_test(NAME integration.pipeline
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/pipeline_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
set_tests_properties(integration.pipeline PROPERTIES LABELS integration TIMEOUT 600)

# xrld --http: a real Prometheus scrapes it while jobs run, headless Chromium opens the dashboard,
# then bad input (Debian's prometheus, chromium and curl).
add_test(NAME integration.http
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/http_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl>)
set_tests_properties(integration.http PROPERTIES LABELS integration TIMEOUT 300)

# The container image's runtime stage without a container engine: a Debian 12 root file system of
# exactly docker/runtime-packages.txt (mmdebstrap, cached under ~/.cache/xrl-image), xrld and
# xrlctl run in it under chroot. Needs root and the Debian archive; its own label (scripts/test.sh's
# first phase runs every label, the sanitizer phase only unit and fuzz).
add_test(NAME image.runtime
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/image/image_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${PROJECT_SOURCE_DIR}/docker/runtime-packages.txt
    ${PROJECT_SOURCE_DIR}/docker/Dockerfile)
set_tests_properties(image.runtime PROPERTIES LABELS image TIMEOUT 900)

# Every dashboard page in headless Chromium against a server holding a job of every kind, checked
# on its visible text (no "undefined", "NaN" or raw enum names).
add_test(NAME integration.dashboard_pages
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/dashboard_pages_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
set_tests_properties(integration.dashboard_pages PROPERTIES LABELS integration TIMEOUT 300)

# The Python client (client/python) against the real xrld: tests/python/run_tests.sh installs the
# package into a venv under the build dir (from Debian's /usr/bin/python3) and runs pytest there.
add_test(NAME integration.python_client
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/run_tests.sh $<TARGET_FILE:xrld>
    ${CMAKE_BINARY_DIR})
set_tests_properties(integration.python_client PROPERTIES LABELS integration TIMEOUT 600)

# Every command the README and docs/ show, run against a fresh xrld (tests/docs/run_doc_commands.sh;
# docs/README.md describes the block markers). The docs run the benchmark programs too, so the test
# exists only in builds that have them.
if(XRL_BUILD_BENCH)
  add_test(NAME integration.docs
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/run_doc_commands.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(integration.docs PROPERTIES LABELS integration TIMEOUT 600)
endif()

if(XRL_FUZZ)
  add_subdirectory(fuzz)
endif()

# Issue 29: a pure-Python CartPole-v1 served through the env bridge gives the built-in's results;
# failures of the env server end jobs FAILED, naming it.
add_test(NAME integration.remote_env
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/remote_env_test.sh
    $<TARGET_FILE:xrld> $<TARGET_FILE:xrlctl> ${CMAKE_BINARY_DIR})
set_tests_properties(integration.remote_env PROPERTIES LABELS integration TIMEOUT 300)
