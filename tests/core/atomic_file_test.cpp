#include "core/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.hpp"
#include "core/provenance.hpp"

namespace dspbench {
namespace {

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "dspbench_atomic_test";
  std::filesystem::remove_all(dir);
  make_directories(dir.string());
  const std::string path = (dir / "row.csv").string();
  write_file_atomically(path, "a,b\n1,2\n");
  write_file_atomically(path, "a,b\n3,4\n");
  EXPECT_EQ(read_file(path), "a,b\n3,4\n");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, UnwritableDirectoryIsNamed) {
  try {
    write_file_atomically("/nonexistent-dir/x.csv", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '/nonexistent-dir/x.csv'"), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, MissingFileIsNamed) {
  try {
    read_file("/nonexistent-file.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot read '/nonexistent-file.csv': no such file");
  }
}

TEST(Provenance, UnknownNameSuggestsNearest) {
  EXPECT_EQ(unknown_name_message("method", "dps", {"bc", "dp", "dsp"}),
            "unknown method 'dps'; did you mean 'dp'? (known: bc, dp, dsp)");
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(hex_digest("abc"), hex_digest("abc"));
  EXPECT_NE(hex_digest("abc"), hex_digest("abd"));
  bool has_commit = false;
  for (const auto& [k, v] : build_provenance()) has_commit = has_commit || (k == "git_commit" && !v.empty());
  EXPECT_TRUE(has_commit);
}

}  // namespace
}  // namespace dspbench
