// Where the binaries find profiles/, grids/ and paper/: never the source tree.
#include "core/data_dir.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "core/atomic_file.hpp"
#include "core/profile.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

namespace fs = std::filesystem;

// Sets DSPBENCH_DATA_DIR for one scope and restores what was there.
class DataDirVariable {
 public:
  explicit DataDirVariable(const std::optional<std::string>& value) {
    if (const char* old = std::getenv("DSPBENCH_DATA_DIR")) saved_ = old;
    if (value) ::setenv("DSPBENCH_DATA_DIR", value->c_str(), 1);
    else ::unsetenv("DSPBENCH_DATA_DIR");
  }
  ~DataDirVariable() {
    if (saved_) ::setenv("DSPBENCH_DATA_DIR", saved_->c_str(), 1);
    else ::unsetenv("DSPBENCH_DATA_DIR");
  }

 private:
  std::optional<std::string> saved_;
};

TEST(DataDir, TheBuildTreeHasItsOwnCopyBesideTheBinaries) {
  const DataDirVariable none(std::nullopt);
  const fs::path dir = data_directory();
  // build/tests/core_tests → build/share/dspbench, filled by the build from profiles/, grids/, paper/.
  EXPECT_EQ(dir, (fs::path(executable_directory()).parent_path() / "share" / "dspbench").lexically_normal());
  EXPECT_TRUE(file_exists(data_path("profiles/smoke.toml")));
  EXPECT_TRUE(file_exists(data_path("grids/paper.toml")));
  EXPECT_TRUE(file_exists(data_path("paper/reported.csv")));
  EXPECT_EQ(read_file(data_path("paper/reported.csv")), read_file(std::string(DSPBENCH_SOURCE_DIR) + "/paper/reported.csv"));
}

TEST(DataDir, TheEnvironmentOverridesAndIsChecked) {
  const fs::path dir = fs::temp_directory_path() / "dspbench_data_dir_test";
  fs::remove_all(dir);
  make_directories((dir / "profiles").string());
  write_file_atomically((dir / "profiles" / "mine.toml").string(), "name = \"mine\"\nseeds = [5]\n");
  {
    const DataDirVariable set(dir.string());
    EXPECT_EQ(data_directory(), dir.string());
    EXPECT_EQ(load_profile("mine", {}).seeds, std::vector<uint64_t>{5});
  }
  const std::string empty = (fs::temp_directory_path() / "dspbench_data_dir_empty").string();
  make_directories(empty);
  const DataDirVariable bad(empty);
  EXPECT_NE(testing::error_text([] { data_directory(); })
                .find("DSPBENCH_DATA_DIR='" + empty + "' is not a dspbench data directory (it has no profiles/ folder)"),
            std::string::npos);
  EXPECT_NE(testing::error_text([] { load_profile("smoke", {}); }).find("DSPBENCH_DATA_DIR"), std::string::npos);
}

}  // namespace
}  // namespace dspbench
