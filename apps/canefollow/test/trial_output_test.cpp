// The output folder's writer (trial_output.hpp) when the disk refuses the bytes: every failed
// write is reported, naming the file and the system's error, never passed over as success.
// /dev/full (every write fails with ENOSPC) stands in for a full disk, reached through a
// symbolic link where the writer expects its file.
#include "trial_output.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "e2e_util.hpp"

namespace canefollow {
namespace {

using ::testing::HasSubstr;

using e2e::fresh_dir;

std::string close_error(TrialWriter& w) {
  try {
    w.close();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(TrialWriter, AFullDiskUnderLogCsvFailsTheCloseNamingTheFileAndTheError) {
  // The rows fit the writer's 1 MiB buffer: nothing fails until the flush at close, which the
  // writer used to leave unchecked (a trial "succeeded" with an empty log).
  const auto dir = fresh_dir("writer_full_log");
  std::filesystem::create_symlink("/dev/full", dir / "log.csv");
  TrialWriter w(dir);
  LogRow row;
  for (int i = 0; i < 100; ++i) {
    row.t_s = i / 120.0;
    w.write_log(row);
  }
  const std::string err = close_error(w);
  EXPECT_THAT(err, HasSubstr((dir / "log.csv").string()));
  EXPECT_THAT(err, HasSubstr("No space left on device"));
}

TEST(TrialWriter, AFailureWhileTheTrialRunsIsKeptUntilTheClose) {
  // 20000 detection rows (about 4 MB) overflow the buffer during the run: the failure then
  // happens inside a row's write and must still be reported at the close, once.
  const auto dir = fresh_dir("writer_full_det");
  std::filesystem::create_symlink("/dev/full", dir / "detections.csv");
  TrialWriter w(dir);
  DetectionRow d;
  for (int i = 0; i < 20000; ++i) w.write_detection(d);
  w.flush();  // the periodic flush does not throw (it runs on the loop's tick)
  const std::string err = close_error(w);
  EXPECT_THAT(err, HasSubstr((dir / "detections.csv").string()));
  EXPECT_THAT(err, HasSubstr("No space left on device"));
  EXPECT_EQ(close_error(w), "no error");  // closed: nothing left to report
}

TEST(TrialWriter, AnIntactFolderClosesWithoutError) {
  const auto dir = fresh_dir("writer_ok");
  TrialWriter w(dir);
  w.write_log(LogRow{});
  w.write_detection(DetectionRow{});
  EXPECT_EQ(close_error(w), "no error");
  EXPECT_GT(std::filesystem::file_size(dir / "log.csv"), 100u);
}

TEST(TrialWriter, WriteTextThatCannotBeWrittenThrowsNamingTheFile) {
  // summary.json is written to summary.json.tmp and renamed; the text is smaller than the
  // stream's buffer, so only the check after closing the stream sees the failure.
  const auto dir = fresh_dir("writer_full_text");
  std::filesystem::create_symlink("/dev/full", dir / "summary.json.tmp");
  TrialWriter w(dir);
  std::string err = "no error";
  try {
    w.write_text("summary.json", "{\"a\": 1}\n");
  } catch (const std::runtime_error& e) {
    err = e.what();
  }
  EXPECT_THAT(err, HasSubstr((dir / "summary.json").string()));
  EXPECT_THAT(err, HasSubstr("No space left on device"));
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));  // nothing reported as written
}

}  // namespace
}  // namespace canefollow
