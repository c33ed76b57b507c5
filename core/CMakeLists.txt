# xrl_core: the library: environments, learning, students, evaluation, explanation, reports and
# exports. No gRPC or Protobuf here.
add_library(xrl_core STATIC
  random/mt19937.cc
  random/pcg64.cc
  random/seed_sequence.cc
  random/sklearn_rand_r.cc
  data/collector.cc
  data/dataset.cc
  data/dataset_io.cc
  envs/acrobot.cc
  envs/cartpole.cc
  envs/env.cc
  envs/exact_math.cc
  envs/mountain_car.cc
  envs/mountain_car_continuous.cc
  envs/pendulum.cc
  envs/registry.cc
  envs/space.cc
  envs/vector_env.cc
  eval/eval_summary.cc
  eval/evaluate.cc
  eval/fidelity.cc
  explain/counterfactual.cc
  explain/decision_explanation.cc
  explain/regions.cc
  explain/tree_export.cc
  imitation/action_values.cc
  imitation/dagger.cc
  imitation/dagger_checkpoint.cc
  nn/adam.cc
  nn/mlp.cc
  report/agent_selection.cc
  report/charts.cc
  report/format.cc
  report/html.cc
  report/paper_reference.cc
  report/policy_map.cc
  report/render.cc
  report/report_builder.cc
  report/report_input.cc
  report/report_page.cc
  report/report_plan.cc
  rl/categorical.cc
  rl/gae.cc
  rl/gaussian.cc
  rl/gaussian_ppo_config.cc
  rl/gaussian_ppo_loss.cc
  rl/gaussian_ppo_teacher.cc
  rl/gaussian_ppo_trainer.cc
  rl/minibatches.cc
  rl/mlp_json.cc
  rl/ppo_config.cc
  rl/ppo_loss.cc
  rl/ppo_teacher.cc
  rl/ppo_teacher_base.cc
  rl/ppo_trainer.cc
  rl/rollout_buffer.cc
  rl/running_stats.cc
  rl/train_checkpoint.cc
  students/cart.cc
  students/feature_order.cc
  students/impurity.cc
  students/logistic_regression.cc
  students/linear_regression.cc
  students/oblique_rounding.cc
  students/oblique_tree.cc
  students/policy_file.cc
  students/r_squared.cc
  students/split_sort.cc
  students/tree.cc
  students/tree_node.cc
  tune/best_start.cc
  tune/cmaes.cc
  tune/compact_tree.cc
  tune/exhaustive_depth2.cc
  tune/mountain_car_bound.cc
  tune/return_evaluator.cc
  tune/tune_tree.cc
  util/base64.cc
  util/byte_codec.cc
  util/file_io.cc
  util/helper_thread.cc
  util/json_parse.cc
  util/json_reader.cc
  util/quote.cc
  util/secret_file.cc
  util/shortest_double.cc
  util/subprocess.cc
)
target_include_directories(xrl_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(xrl_core
  PUBLIC absl::status absl::statusor absl::strings absl::str_format absl::synchronization Eigen3::Eigen nlohmann_json::nlohmann_json
    Threads::Threads
  PRIVATE xrl_build_flags)
# Consumers that inline core arithmetic must not contract it either (golden/SPEC.md §0).
target_compile_options(xrl_core PUBLIC -ffp-contract=off)

# xrl_export: students as ONNX models and C functions, and ONNX teachers read in (core/export/).
# A target of its own because it links ONNX's protobuf messages (Debian's libonnx-dev, found in
# the top-level CMakeLists.txt); xrl_core stays free of them.
add_library(xrl_export STATIC
  export/c_export.cc
  export/float32_threshold.cc
  export/onnx_continuous_policy.cc
  export/onnx_export.cc
  export/onnx_graph.cc
  export/onnx_model.cc
  export/onnx_ops.cc
  export/onnx_policy.cc
  export/onnx_teacher_graph.cc
  export/onnx_tensor.cc
  export/report_exports.cc
  export/saved_policy.cc
  export/student_env.cc
  export/student_export.cc
  export/teacher_export.cc
  export/vec_normalize.cc
)
target_link_libraries(xrl_export PUBLIC xrl_core onnx PRIVATE xrl_build_flags)
target_compile_definitions(xrl_export PRIVATE XRL_VERSION="${PROJECT_VERSION}")
