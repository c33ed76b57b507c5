// The PPO config keys `submit train --config` takes, with each preset's value and the allowed
// range, for --help. Generated: the keys are xrl.v1.PpoOverrides' fields, the values come from
// the presets (core/rl/ppo_config.h, gaussian_ppo_config.h) and each range from the presets'
// Validate() (one home per fact: nothing here restates a range).
#ifndef XRL_CLIENT_PPO_CONFIG_HELP_H_
#define XRL_CLIENT_PPO_CONFIG_HELP_H_

#include <string>

namespace xrl::client {

// The allowed values of PPO config key `key` as Validate() states them ("1..1024", "(0, 1]",
// "tanh, relu"), "true or false" for a flag, "any" when Validate() bounds nothing; "" for a key
// that is not one.
std::string PpoKeyRange(const std::string& key);

// A table: KEY, RANGE and one column per registered environment with its preset's value ("-"
// where the key does not apply to it).
std::string PpoConfigKeysHelp();

}  // namespace xrl::client

#endif  // XRL_CLIENT_PPO_CONFIG_HELP_H_
