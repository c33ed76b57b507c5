// JobKindId: the one name table (every JobSpec case once, names as the stores have always written
// them), parsing at the edge, and what the stores do with the text.
#include "server/job_kind_id.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <set>
#include <sstream>
#include <string>

#include "server/local_artifact_store.h"
#include "server/sqlite_job_store.h"
#include "tests/server/job_records.h"
#include "tests/testdata_path.h"

namespace xrl::server {
namespace {

using ::testing::HasSubstr;

TEST(JobKindIdTest, EveryJobSpecCaseHasOneKindAndOneName) {
  const google::protobuf::OneofDescriptor* cases =
      v1::JobSpec::descriptor()->FindOneofByName("kind");
  ASSERT_NE(cases, nullptr);
  std::set<JobKindId> kinds;
  std::set<std::string> names;
  for (int i = 0; i < cases->field_count(); ++i) {
    v1::JobSpec spec;
    spec.GetReflection()->MutableMessage(&spec, cases->field(i));
    const std::optional<JobKindId> kind = JobKindOf(spec);
    ASSERT_TRUE(kind.has_value()) << cases->field(i)->name();
    kinds.insert(*kind);
    names.insert(JobKindName(*kind));
    EXPECT_EQ(FindJobKind(JobKindName(*kind)), kind) << JobKindName(*kind);
  }
  EXPECT_EQ(kinds.size(), static_cast<size_t>(cases->field_count()));
  EXPECT_EQ(names.size(), kinds.size());
  EXPECT_EQ(JobKindOf(v1::JobSpec()), std::nullopt);
}

TEST(JobKindIdTest, NamesAreTheTextStoresAndClientsHaveAlwaysUsed) {
  // Changing one of these would make existing databases unreadable and break clients' filters.
  EXPECT_EQ(JobKindNameList(), "train, collect, distill, evaluate, pipeline, upload, import");
  EXPECT_EQ(JobKindName(JobKindId::kImport), "import");
  v1::JobSpec spec;
  spec.mutable_teacher_import();
  EXPECT_EQ(JobKindOf(spec), JobKindId::kImport);
}

TEST(JobKindIdTest, ParseRefusesAnUnknownNameListingTheKnownOnes) {
  EXPECT_EQ(*ParseJobKind("kind", "distill"), JobKindId::kDistill);
  const absl::StatusOr<JobKindId> bad = ParseJobKind("kind", "Train");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(),
              HasSubstr("kind: 'Train' is not one of: train, collect, distill"));
  EXPECT_EQ(FindJobKind(""), std::nullopt);
  // A hostile name is cut short in the message.
  const std::string huge(10000, 'x');
  EXPECT_LT(ParseJobKind("kind", huge).status().message().size(), 200u);
}

TEST(JobKindIdTest, PrintsItsName) {
  std::ostringstream out;
  out << JobKindId::kEvaluate;
  EXPECT_EQ(out.str(), "evaluate");
}

class JobKindStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = xrl::testing::MakeTempDir("xrl_job_kind_test_");
    std::filesystem::create_directory(dir_ / "artifacts");
    artifacts_ = std::make_unique<LocalArtifactStore>((dir_ / "artifacts").string());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Db() const { return (dir_ / "jobs.db").string(); }
  std::unique_ptr<SqliteJobStore> Open() {
    absl::StatusOr<std::unique_ptr<SqliteJobStore>> store =
        SqliteJobStore::Open(Db(), artifacts_.get());
    EXPECT_TRUE(store.ok()) << store.status();
    return store.ok() ? *std::move(store) : nullptr;
  }
  // Runs `sql` on the database file directly; the first column of the first row, if any.
  std::string Sql(const std::string& sql) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(Db().c_str(), &db), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
    std::string out;
    if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
      out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return out;
  }

  std::filesystem::path dir_;
  std::unique_ptr<LocalArtifactStore> artifacts_;
};

TEST_F(JobKindStoreTest, TheStoreWritesTheNameAndReadsItBack) {
  std::unique_ptr<SqliteJobStore> store = Open();
  ASSERT_NE(store, nullptr);
  const absl::StatusOr<JobRecord> train = store->Insert(NewJob("train"), {}, 100, std::nullopt);
  ASSERT_TRUE(train.ok()) << train.status();
  const absl::StatusOr<JobRecord> upload =
      store->Insert(NewJob("upload", v1::SUCCEEDED), {}, 100, std::string("{}"));
  ASSERT_TRUE(upload.ok()) << upload.status();
  store.reset();
  EXPECT_EQ(Sql("SELECT kind FROM jobs WHERE id = '" + train->id + "'"), "train");
  EXPECT_EQ(Sql("SELECT kind FROM jobs WHERE id = '" + upload->id + "'"), "upload");
  store = Open();
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->Get(train->id, false)->kind, JobKindId::kTrain);
  EXPECT_EQ(store->Get(upload->id, false)->kind, JobKindId::kUpload);
  // The filter binds the same text.
  JobFilter filter;
  filter.kind = JobKindId::kUpload;
  const absl::StatusOr<JobPage> page = store->List(filter);
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->jobs.size(), 1u);
  EXPECT_EQ(page->jobs[0].id, upload->id);
}

TEST_F(JobKindStoreTest, ARowOfAnUnknownKindReadsAsDataLossNamingIt) {
  std::unique_ptr<SqliteJobStore> store = Open();
  ASSERT_NE(store, nullptr);
  const absl::StatusOr<JobRecord> job = store->Insert(NewJob("train"), {}, 100, std::nullopt);
  ASSERT_TRUE(job.ok()) << job.status();
  store.reset();
  Sql("UPDATE jobs SET kind = 'tune' WHERE id = '" + job->id + "'");
  store = Open();
  ASSERT_NE(store, nullptr);
  const absl::StatusOr<JobRecord> read = store->Get(job->id, false);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->state, v1::FAILED);
  EXPECT_EQ(read->error_code, static_cast<int>(absl::StatusCode::kDataLoss));
  EXPECT_THAT(read->error, HasSubstr("unknown kind 'tune'"));
}

}  // namespace
}  // namespace xrl::server
