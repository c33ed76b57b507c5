// Names value-parameterised tests after the environment id ("CartPole-v1" -> "CartPole_v1").
#ifndef XRL_TESTS_ENV_PARAM_NAME_H_
#define XRL_TESTS_ENV_PARAM_NAME_H_

#include <gtest/gtest.h>

#include <string>

namespace xrl::testing {

inline std::string EnvParamName(const ::testing::TestParamInfo<std::string>& param) {
  std::string name = param.param;
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return name;
}

}  // namespace xrl::testing

#endif  // XRL_TESTS_ENV_PARAM_NAME_H_
