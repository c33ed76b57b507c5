find_package(benchmark CONFIG REQUIRED)

add_executable(env_bench env_bench.cc)
target_link_libraries(env_bench PRIVATE xrl_core benchmark::benchmark xrl_build_flags)
