// The fuzz corpus's copies of shipped grids and profiles (fuzz/corpus/<kind>/<name>.toml beside
// grids/<name>.toml or profiles/<name>.toml) are the shipped files as they are now: a stale copy
// leaves the parsers of newer sections without a seed (issue 33: the paper grid's copy had no
// [artefact.table], [[category]], [[figure]] or [[claim]]).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <sstream>
#include <string>

#include "core/atomic_file.hpp"

namespace dspbench {
namespace {

const std::string kSource = DSPBENCH_SOURCE_DIR;

int check_copies(const std::string& corpus, const std::string& shipped) {
  int copies = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSource + "/" + corpus)) {
    const std::string original = kSource + "/" + shipped + "/" + entry.path().filename().string();
    if (!std::filesystem::exists(original)) continue;  // a corpus file of its own
    ++copies;
    EXPECT_TRUE(read_file(entry.path().string()) == read_file(original))
        << entry.path().string() << " is a stale copy of " << original << ": copy it again";
  }
  return copies;
}

TEST(FuzzCorpus, CopiesOfShippedGridsAndProfilesAreCurrent) {
  EXPECT_GE(check_copies("fuzz/corpus/grid", "grids"), 1);          // paper.toml
  EXPECT_GE(check_copies("fuzz/corpus/profile", "profiles"), 4);    // nightly, paper, quick, smoke
  // Section headers, not their mentions in the format's comment at the top.
  std::set<std::string> headers;
  std::istringstream paper(read_file(kSource + "/fuzz/corpus/grid/paper.toml"));
  for (std::string line; std::getline(paper, line);) {
    const size_t start = line.find_first_not_of(' ');
    if (start != std::string::npos && line[start] == '[') headers.insert(line.substr(start, line.find(']', start) - start + 1 +
                                                                                    (line.compare(start, 2, "[[") == 0)));
  }
  for (const char* section : {"[[artefact]]", "[artefact.table]", "[[artefact.table.aggregate]]", "[[category]]", "[[figure]]",
                              "[[claim]]"})
    EXPECT_EQ(headers.count(section), 1u) << "the paper grid's seed has no " << section;
}

}  // namespace
}  // namespace dspbench
