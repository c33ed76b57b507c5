// xrlctl jobs delete: remove a finished job and its artifact.
#include <iostream>
#include <memory>

#include "client/command_error.h"
#include "client/commands.h"
#include "client/connection.h"
#include "client/json_writer.h"

namespace xrl::client {

void RegisterJobsDelete(CLI::App& jobs, const GlobalOptions& global) {
  auto id = std::make_shared<std::string>();
  CLI::App* del = jobs.add_subcommand("delete", "Delete a finished job and its artifact");
  del->add_option("ID", *id, "Job id")->required();
  del->callback([&global, id] {
    ThrowIfError(MakeJobClient(global).Delete(*id), "jobs delete");
    if (global.output == "json") {
      // DeleteJobResponse is empty: say which job went.
      JsonWriter w;
      w.BeginObject().Key("deleted").String(*id).EndObject();
      std::cout << w.str() << "\n";
    } else {
      std::cout << "deleted " << *id << "\n";
    }
  });
}

}  // namespace xrl::client
