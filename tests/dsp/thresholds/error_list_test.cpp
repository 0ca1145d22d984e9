#include "dsp/thresholds/error_list.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::thresholds {
namespace {

// Each test gets its own directory so parallel ctest runs do not share files.
std::string write_file(const std::string& name, const std::string& contents) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "dspbench_error_list" / info->name();
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / name;
  std::ofstream(path) << contents;
  return path.string();
}

std::string error_text(const std::string& path) {
  try {
    read_error_list(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(ErrorList, OneNumberPerLine) {
  const std::string path = write_file("errors.txt", "0.5\n\n  1e-3 \r\n+2\n\n");
  const ErrorList list = read_error_list_with_lines(path);
  EXPECT_EQ(list.values, (std::vector<double>{0.5, 1e-3, 2.0}));
  EXPECT_EQ(list.lines, (std::vector<std::size_t>{1, 3, 4}));
}

TEST(ErrorList, CsvPicksErrorColumn) {
  const std::string path =
      write_file("batch.csv", "step,\"error\",perturbed\n0,0.25,1\n\n1,0.125,0\n");
  EXPECT_EQ(read_error_list(path), (std::vector<double>{0.25, 0.125}));
}

TEST(ErrorList, HeaderOnlyErrorColumn) {
  const std::string path = write_file("single.csv", "error\n3\n4\n");
  EXPECT_EQ(read_error_list(path), (std::vector<double>{3, 4}));
}

TEST(ErrorList, BadTokenNamesFileAndLine) {
  const std::string path = write_file("errors.txt", "1\n2\n3\n\n5\n6\nabc\n8\n");
  const std::string text = error_text(path);
  EXPECT_NE(text.find("errors.txt:7: 'abc' is not a finite number"), std::string::npos) << text;
}

TEST(ErrorList, NonFiniteIsRejected) {
  const std::string text = error_text(write_file("errors.txt", "1\nnan\n"));
  EXPECT_NE(text.find("errors.txt:2: 'nan' is not a finite number"), std::string::npos) << text;
  const std::string inf = error_text(write_file("inf.csv", "id,error\n0,inf\n"));
  EXPECT_NE(inf.find("inf.csv:2: 'inf' is not a finite number"), std::string::npos) << inf;
}

TEST(ErrorList, CsvWithoutErrorColumn) {
  const std::string text = error_text(write_file("other.csv", "step,delta\n0,1\n"));
  EXPECT_NE(text.find("other.csv:1:"), std::string::npos) << text;
  EXPECT_NE(text.find("no header column named 'error'"), std::string::npos) << text;
}

TEST(ErrorList, ShortCsvRow) {
  const std::string text = error_text(write_file("short.csv", "step,error\n0,1\n7\n"));
  EXPECT_NE(text.find("short.csv:3: expected 2 columns"), std::string::npos) << text;
}

TEST(ErrorList, MissingAndEmptyFilesNameTheFile) {
  const std::string missing = error_text("/nonexistent/dir/errors.txt");
  EXPECT_NE(missing.find("cannot open error list '/nonexistent/dir/errors.txt'"),
            std::string::npos)
      << missing;
  const std::string path = write_file("empty.txt", "\n  \n");
  const std::string empty = error_text(path);
  EXPECT_NE(empty.find("error list '" + path + "' is empty"), std::string::npos) << empty;
}

TEST(ErrorList, LogSpaceValidationNamesTheLine) {
  const std::string path = write_file("errors.txt", "0.1\n\n0.2\n0\n");
  const ErrorList list = read_error_list_with_lines(path);
  validate_for_threshold(list, "mean");  // mean accepts zeros
  try {
    validate_for_threshold(list, "otsu");
    FAIL() << "expected dspbench::Error";
  } catch (const Error& e) {
    const std::string text = e.what();
    EXPECT_NE(text.find("errors.txt:4: error 0 is not > 0; threshold 'otsu' works on log(error)"),
              std::string::npos)
        << text;
  }
}

}  // namespace
}  // namespace dspbench::thresholds
