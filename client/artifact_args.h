// Flag storage shared by the artifact verbs, and where their output goes.
#ifndef XRL_CLIENT_ARTIFACT_ARGS_H_
#define XRL_CLIENT_ARTIFACT_ARGS_H_

#include <string>
#include <vector>

namespace xrl::client {

struct ArtifactArgs {
  std::string id;
  std::string file;
  std::string env_id;
  std::string format = "json";
  std::string out;
  std::vector<float> obs;
};

// Writes `content` to `path` atomically, or to stdout when `path` is empty (CommandError on
// failure).
void Emit(const std::string& content, const std::string& path);

}  // namespace xrl::client

#endif  // XRL_CLIENT_ARTIFACT_ARGS_H_
