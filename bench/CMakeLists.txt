find_package(benchmark CONFIG REQUIRED)

add_executable(env_bench env_bench.cc)
target_link_libraries(env_bench PRIVATE xrl_core benchmark::benchmark xrl_build_flags)

# Training benchmark (not a Google Benchmark: one long run per environment and seed).
add_executable(ppo_bench ppo_bench.cc)
target_link_libraries(ppo_bench PRIVATE xrl_core xrl_build_flags)

# Gaussian PPO on the continuous environments (one long run per environment and seed).
add_executable(gaussian_ppo_bench gaussian_ppo_bench.cc)
target_link_libraries(gaussian_ppo_bench PRIVATE xrl_core xrl_build_flags)
add_executable(continuous_bc_bench continuous_bc_bench.cc)
target_link_libraries(continuous_bc_bench PRIVATE xrl_core xrl_build_flags)

add_executable(students_bench students_bench.cc)
target_link_libraries(students_bench PRIVATE xrl_core benchmark::benchmark xrl_build_flags)

add_executable(counterfactual_bench counterfactual_bench.cc)
target_link_libraries(counterfactual_bench PRIVATE xrl_core benchmark::benchmark xrl_build_flags)

add_executable(bc_bench bc_bench.cc)
target_link_libraries(bc_bench PRIVATE xrl_core xrl_build_flags)

add_executable(imitation_bench imitation_bench.cc)
target_link_libraries(imitation_bench PRIVATE xrl_core xrl_build_flags)

# Return-tuned trees and the exhaustive depth-2 search (one long run per environment and seed).
add_executable(tune_bench tune_bench.cc)
target_link_libraries(tune_bench PRIVATE xrl_core xrl_build_flags)

# Structure searches for trees beyond tuning an imitation tree (random restarts, iterated local
# search): the "best found" evidence where no exhaustive search is feasible.
add_executable(tree_search_bench tree_search_bench.cc)
target_link_libraries(tree_search_bench PRIVATE xrl_core xrl_build_flags)

# Job-layer scale (a gRPC client of a running xrld; see job_scale_bench.sh).
add_executable(job_scale_bench job_scale_bench.cc)
target_link_libraries(job_scale_bench PRIVATE xrl_proto gRPC::grpc++ xrl_build_flags)

# Forward pass of an imported ONNX teacher against xrl's own.
add_executable(onnx_teacher_bench onnx_teacher_bench.cc)
target_link_libraries(onnx_teacher_bench PRIVATE xrl_export benchmark::benchmark xrl_build_flags)

# Steps per second through the environment bridge (a gRPC client of a Python env server; see
# remote_env_bench.sh, which also measures the plain Python loop).
add_executable(remote_env_bench remote_env_bench.cc)
target_link_libraries(remote_env_bench PRIVATE xrl_server_lib xrl_build_flags)

# Oblique trees beside axis-aligned ones: returns at depth 1..3 and the Acrobot-v1 fit time.
add_executable(oblique_bench oblique_bench.cc)
target_link_libraries(oblique_bench PRIVATE xrl_core xrl_build_flags)
