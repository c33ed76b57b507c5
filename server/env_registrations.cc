#include "server/env_registrations.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "spdlog/spdlog.h"

namespace xrl::server {
namespace {

constexpr size_t kMaxIdLength = 128;

absl::Status CheckId(const std::string& env_id) {
  if (env_id.empty() || env_id.size() > kMaxIdLength) {
    return absl::InvalidArgumentError(
        absl::StrCat("env_id: ", env_id.size(), " characters; allowed 1..", kMaxIdLength));
  }
  for (char c : env_id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == ':' || c == '/' || c == '-';
    if (!ok) {
      return absl::InvalidArgumentError(
          absl::StrCat("env_id: character '", std::string(1, c),
                       "' is not allowed; allowed A-Z a-z 0-9 . _ : / -"));
    }
  }
  if (envs::EnvRegistry::IsBuiltin(env_id)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "env_id: ", env_id, " is a built-in environment; register yours under another id"));
  }
  return absl::OkStatus();
}

absl::Status CheckPreset(const std::string& preset, const envs::EnvSpec& spec) {
  if (preset.empty()) return absl::OkStatus();
  absl::StatusOr<const envs::EnvSpec*> builtin = envs::FindEnv(preset);
  if (!envs::EnvRegistry::IsBuiltin(preset) || !builtin.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("ppo_preset: ", preset, " is not a built-in environment"));
  }
  if ((*builtin)->continuous_actions() != spec.continuous_actions()) {
    return absl::InvalidArgumentError(
        absl::StrCat("ppo_preset: ", preset, " has ",
                     (*builtin)->continuous_actions() ? "continuous" : "discrete", " actions, ",
                     spec.id, " has the other kind"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<envs::EnvSpec> EnvRegistrations::Add(const std::string& env_id,
                                                    const std::string& target,
                                                    const std::string& ppo_preset) {
  if (absl::Status s = CheckId(env_id); !s.ok()) return s;
  if (target.empty()) return absl::InvalidArgumentError("target: required (HOST:PORT)");
  if (std::find(options_.allowed_targets.begin(), options_.allowed_targets.end(), target) ==
      options_.allowed_targets.end()) {
    return absl::PermissionDeniedError(absl::StrCat(
        "target: ", target, " is not allowed; start xrld with --allow-env-target ", target,
        options_.allowed_targets.empty()
            ? " (no target is allowed now)"
            : absl::StrCat(" (allowed now: ", absl::StrJoin(options_.allowed_targets, ","), ")")));
  }
  const RemoteEnvTarget where{target, options_.call_timeout};
  absl::StatusOr<RemoteEnvDescription> d = DescribeRemoteEnv(env_id, where);
  if (!d.ok()) return d.status();
  if (absl::Status s = CheckPreset(ppo_preset, d->spec); !s.ok()) return s;
  d->spec.ppo_preset = ppo_preset;
  StoredEnv stored{env_id, target, ppo_preset, d->serialized, NowMs()};
  if (absl::Status s = store_->PutEnv(stored); !s.ok()) return s;
  envs::EnvSpec spec = d->spec;
  if (absl::Status s = registry_->Add(RemoteEnvEntry(*std::move(d), where)); !s.ok()) return s;
  spdlog::info("environment {} registered at {}", env_id, target);
  return spec;
}

absl::Status EnvRegistrations::Remove(const std::string& env_id) {
  if (envs::EnvRegistry::IsBuiltin(env_id)) {
    return absl::InvalidArgumentError(
        absl::StrCat("env_id: ", env_id, " is a built-in environment and cannot be removed"));
  }
  if (absl::Status s = store_->DeleteEnv(env_id); !s.ok()) return s;
  // Absent here when registered by another replica and never used on this one.
  if (absl::Status s = registry_->Remove(env_id); !s.ok() && !absl::IsNotFound(s)) return s;
  return absl::OkStatus();
}

absl::StatusOr<envs::EnvEntry> EnvRegistrations::EntryOf(const StoredEnv& stored) const {
  // A registration made under another --allow-env-target (another replica, an earlier run) is
  // never dialled unless this server allows its target too.
  if (std::find(options_.allowed_targets.begin(), options_.allowed_targets.end(), stored.target) ==
      options_.allowed_targets.end()) {
    return absl::PermissionDeniedError(
        absl::StrCat("environment ", stored.id, ": target ", stored.target,
                     " is not allowed by this server's --allow-env-target"));
  }
  absl::StatusOr<RemoteEnvDescription> d = ParseRemoteEnvDescription(stored.id, stored.description);
  if (!d.ok()) return d.status();
  d->spec.ppo_preset = stored.ppo_preset;
  return RemoteEnvEntry(*std::move(d), {stored.target, options_.call_timeout});
}

absl::Status EnvRegistrations::LoadAll() {
  absl::StatusOr<std::vector<StoredEnv>> stored = store_->ListEnvs();
  if (!stored.ok()) return stored.status();
  for (const StoredEnv& env : *stored) {
    absl::StatusOr<envs::EnvEntry> entry = EntryOf(env);
    if (!entry.ok()) {
      spdlog::warn("stored environment {} skipped: {}", env.id, entry.status().ToString());
      continue;
    }
    if (absl::Status s = registry_->Add(*std::move(entry)); !s.ok()) return s;
  }
  registry_->SetResolver([this](std::string_view id) -> std::optional<envs::EnvEntry> {
    absl::StatusOr<std::vector<StoredEnv>> all = store_->ListEnvs();
    if (!all.ok()) return std::nullopt;
    for (const StoredEnv& env : *all) {
      if (env.id != id) continue;
      absl::StatusOr<envs::EnvEntry> entry = EntryOf(env);
      if (entry.ok()) return *std::move(entry);
    }
    return std::nullopt;
  });
  return absl::OkStatus();
}

absl::StatusOr<std::vector<envs::EnvEntry>> EnvRegistrations::List() const {
  absl::StatusOr<std::vector<StoredEnv>> stored = store_->ListEnvs();
  if (!stored.ok()) return stored.status();
  std::vector<envs::EnvEntry> out;
  for (const StoredEnv& env : *stored) {
    absl::StatusOr<envs::EnvEntry> entry = EntryOf(env);
    if (entry.ok()) out.push_back(*std::move(entry));
  }
  return out;
}

}  // namespace xrl::server
