// xrl.v1.EnvironmentService: validates requests, converts them, and delegates to core/envs and
// the SessionManager. Thread-safe (all state lives in the SessionManager).
#ifndef XRL_SERVER_ENVIRONMENT_SERVICE_H_
#define XRL_SERVER_ENVIRONMENT_SERVICE_H_

#include "server/auth.h"
#include "server/session_manager.h"
#include "xrl/v1/environment.grpc.pb.h"

namespace xrl::server {

class EnvironmentServiceImpl final : public xrl::v1::EnvironmentService::Service {
 public:
  // `sessions` and `auth` must outlive the service.
  EnvironmentServiceImpl(SessionManager* sessions, const TokenAuth* auth)
      : sessions_(sessions), auth_(auth) {}

  grpc::Status ListEnvironments(grpc::ServerContext* context,
                                const xrl::v1::ListEnvironmentsRequest* request,
                                xrl::v1::ListEnvironmentsResponse* response) override;
  grpc::Status ResetSession(grpc::ServerContext* context,
                            const xrl::v1::ResetSessionRequest* request,
                            xrl::v1::ResetSessionResponse* response) override;
  grpc::Status StepSession(grpc::ServerContext* context, const xrl::v1::StepSessionRequest* request,
                           xrl::v1::StepResponse* response) override;
  grpc::Status CloseSession(grpc::ServerContext* context,
                            const xrl::v1::CloseSessionRequest* request,
                            xrl::v1::CloseSessionResponse* response) override;
  grpc::Status StepFromState(grpc::ServerContext* context,
                             const xrl::v1::StepFromStateRequest* request,
                             xrl::v1::StepResponse* response) override;

 private:
  SessionManager* sessions_;  // not owned
  const TokenAuth* auth_;     // not owned
};

}  // namespace xrl::server

#endif  // XRL_SERVER_ENVIRONMENT_SERVICE_H_
