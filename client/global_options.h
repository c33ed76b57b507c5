// Flags shared by every xrlctl verb.
#ifndef XRL_CLIENT_GLOBAL_OPTIONS_H_
#define XRL_CLIENT_GLOBAL_OPTIONS_H_

#include <string>

namespace xrl::client {

struct GlobalOptions {
  // xrld address HOST:PORT (flag --server, env XRL_SERVER).
  std::string server = "127.0.0.1:50051";
  // Output format of read verbs: "table" or "json".
  std::string output = "table";
  // Deadline of each RPC, in seconds.
  int timeout_seconds = 30;
  // File holding xrld's bearer token (flag --token-file, env XRL_TOKEN_FILE); empty: none.
  std::string token_file;
  // Its contents, read once by main() before any verb runs.
  std::string token;
  // PEM root certificates to verify xrld's TLS certificate (flag --tls-ca, env XRL_TLS_CA);
  // empty: plaintext.
  std::string tls_ca;
};

}  // namespace xrl::client

#endif  // XRL_CLIENT_GLOBAL_OPTIONS_H_
