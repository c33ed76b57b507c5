#include "server/csv_row_counter.h"

#include <gtest/gtest.h>

#include <string>

#include "server/admission.h"

namespace xrl::server {
namespace {

TEST(CsvRowCounterTest, CountsDataRowsAfterTheHeaderAcrossAnyChunking) {
  const std::string csv = "obs_0,obs_1,action\r\n1,2,0\r\n\r\n  \n3,4,1\n5,6,0";
  for (size_t chunk = 1; chunk <= csv.size(); ++chunk) {
    CsvRowCounter counter;
    for (size_t i = 0; i < csv.size(); i += chunk) counter.Add(csv.substr(i, chunk));
    EXPECT_EQ(counter.rows(), 3) << "chunks of " << chunk;  // blank lines are not rows
  }
  CsvRowCounter empty;
  EXPECT_EQ(empty.rows(), 0);
  empty.Add("obs_0,action\n");
  EXPECT_EQ(empty.rows(), 0);
}

// Issue 25 item 7: --max-dataset-rows bounded collects but not uploads.
TEST(CsvRowCounterTest, AdmitUploadRowsNamesTheLimitAndTheFlag) {
  AdmissionLimits limits;
  limits.max_dataset_rows = 1000;
  EXPECT_TRUE(AdmitUploadRows("data", 1000, limits).ok());
  const absl::Status s = AdmitUploadRows("data", 1001, limits);
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(s.message(),
            "data: the upload passed this server's limit of 1000 dataset rows (xrld "
            "--max-dataset-rows); refused at row 1001");
}

}  // namespace
}  // namespace xrl::server
