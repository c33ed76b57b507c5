// One conformance suite for every JobStore (tests/server/job_store_conformance_test.cc): what the
// JobStore contract (server/job_store.h) promises, whatever the store. Each store's test file
// instantiates it with a harness that makes a fresh, empty store of its kind
// (INSTANTIATE_TEST_SUITE_P(Sqlite, JobStoreConformanceTest, ...)); behaviour only one store has
// (SQLite's quarantine and schema checks, PostgreSQL's leases, replicas and content-addressed
// artifacts) keeps its own tests there.
#ifndef XRL_TESTS_SERVER_JOB_STORE_CONFORMANCE_H_
#define XRL_TESTS_SERVER_JOB_STORE_CONFORMANCE_H_

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <ostream>
#include <string>

#include "server/artifact_store.h"
#include "server/job_store.h"

namespace xrl::server::testing {

// A fresh store of one kind and what the suite needs around it. Not thread-safe.
class JobStoreHarness {
 public:
  virtual ~JobStoreHarness() = default;
  // The store under test (owned by the harness; replaced by Reopen).
  virtual JobStore* store() = 0;
  // Where the store keeps its artifacts (owned by the harness).
  virtual const ArtifactStore* artifacts() = 0;
  // Closes the store and opens it again on the same data, as a restarted server does.
  virtual void Reopen() = 0;
};

struct JobStoreKind {
  std::string name;  // the test name suffix, e.g. "Sqlite"
  std::function<std::unique_ptr<JobStoreHarness>()> make;
};

class JobStoreConformanceTest : public ::testing::TestWithParam<JobStoreKind> {
 protected:
  void SetUp() override {
    harness_ = GetParam().make();
    ASSERT_NE(harness_, nullptr);
    ASSERT_NE(harness_->store(), nullptr);
  }
  void TearDown() override { harness_.reset(); }

  JobStore& store() { return *harness_->store(); }
  const ArtifactStore& artifacts() { return *harness_->artifacts(); }

  std::unique_ptr<JobStoreHarness> harness_;
};

// gtest prints a parameter in every test's listing: its name.
inline void PrintTo(const JobStoreKind& kind, std::ostream* os) { *os << kind.name; }

// The parameter's name, for gtest's test names.
inline std::string JobStoreKindName(const ::testing::TestParamInfo<JobStoreKind>& info) {
  return info.param.name;
}

}  // namespace xrl::server::testing

#endif  // XRL_TESTS_SERVER_JOB_STORE_CONFORMANCE_H_
