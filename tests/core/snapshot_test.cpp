// The snapshot format (core/snapshot.hpp): values come back as written, and every way a file can
// be unusable is a SnapshotError that names the file and the reason.
#include "core/snapshot.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/rng.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

using testing::error_text;

struct Point {
  int step = 0;
  double rate = 0;
  std::string label;
  template <class Io, class Self>
  static void snapshot_fields(Io& io, Self& p) {
    io(p.step, p.rate, p.label);
  }
};

// A class that restores by itself, as a model does (with a size it insists on).
struct Weights {
  std::vector<float> values = std::vector<float>(5, 0.0f);
  void save(SnapshotWriter& out) const { out(values); }
  void restore(SnapshotReader& in) { in.same_size(values, "the weights"); }
};

std::string temp_file(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "dspbench_snapshot_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(Snapshot, ValuesComeBackAsWritten) {
  Rng rng(5);
  rng.normal();  // leaves a spare normal cached: part of the state
  Weights weights;
  weights.values = {1.5f, -2.0f, 0.0f, 3.25f, 1e-30f};
  SnapshotWriter out;
  out(true, 42, int64_t{-7}, 0.1, std::string("a,b;c"), std::vector<uint8_t>{1, 0, 1},
      std::vector<Point>{{3, 0.5, "x"}, {6, 1.0, ""}}, rng, weights);
  const std::string path = temp_file("values.resume");
  write_snapshot(path, out);

  SnapshotReader in = read_snapshot(path);
  bool flag = false;
  int number = 0;
  int64_t wide = 0;
  double real = 0;
  std::string text;
  std::vector<uint8_t> mask;
  std::vector<Point> points;
  Rng restored(99);
  Weights back;
  in(flag, number, wide, real, text, mask, points, restored, back);
  in.expect_end();
  EXPECT_TRUE(flag);
  EXPECT_EQ(number, 42);
  EXPECT_EQ(wide, -7);
  EXPECT_EQ(real, 0.1);
  EXPECT_EQ(text, "a,b;c");
  EXPECT_EQ(mask, (std::vector<uint8_t>{1, 0, 1}));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1].step, 6);
  EXPECT_EQ(points[0].label, "x");
  EXPECT_EQ(back.values, weights.values);
  // The restored engine continues the stream, the cached normal first.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(restored.normal(), rng.normal());
  EXPECT_EQ(restored.next_u64(), rng.next_u64());
}

TEST(Snapshot, ReadsThatDoNotFitNameTheFileAndWhat) {
  SnapshotWriter out;
  out(std::vector<float>(3, 1.0f), uint8_t{2});
  const std::string path = temp_file("fit.resume");
  write_snapshot(path, out);
  Weights weights;
  EXPECT_EQ(error_text([&] {
              SnapshotReader in = read_snapshot(path);
              in(weights);
            }),
            "snapshot '" + path + "': the weights has 3 values, this run 5");
  EXPECT_EQ(error_text([&] {
              SnapshotReader in = read_snapshot(path);
              std::vector<float> any;
              bool flag = false;
              in(any, flag);
            }),
            "snapshot '" + path + "': a flag holds 2 at offset 20");
  EXPECT_EQ(error_text([&] {
              SnapshotReader in = read_snapshot(path);
              std::vector<float> any;
              in(any);
              in.expect_end();
            }),
            "snapshot '" + path + "': 1 bytes left over after the state this build reads");
  EXPECT_EQ(error_text([&] {
              SnapshotReader in = read_snapshot(path);
              std::vector<float> any;
              uint8_t byte = 0;
              double more = 0;
              in(any, byte, more);
            }),
            "snapshot '" + path + "': truncated: a number of 8 bytes at offset 21, 0 left");
  // A damaged length fails before anything is allocated for it.
  SnapshotWriter huge;
  huge(uint64_t{1} << 60);
  write_snapshot(path, huge);
  EXPECT_EQ(error_text([&] {
              SnapshotReader in = read_snapshot(path);
              std::vector<double> any;
              in(any);
            }),
            "snapshot '" + path + "': a list of 1152921504606846976 values runs past the end");
}

TEST(Snapshot, UnusableFilesAreSnapshotErrors) {
  SnapshotWriter out;
  out(std::string("payload"));
  const std::string path = temp_file("file.resume");
  write_snapshot(path, out);
  const std::string good = read_file(path);
  auto reading = [&](const std::string& content) {
    write_file_atomically(path, content);
    try {
      read_snapshot(path);
    } catch (const SnapshotError& e) {
      return std::string(e.what());
    }
    return std::string("(no SnapshotError)");
  };
  const std::string name = "snapshot '" + path + "': ";
  EXPECT_EQ(reading(good.substr(0, good.size() - 1)), name + "truncated: 14 payload bytes, its header says 15");
  EXPECT_EQ(reading(good + "?"), name + "too long: 16 payload bytes, its header says 15");
  std::string flipped = good;
  flipped.back() ^= 1;
  EXPECT_EQ(reading(flipped), name + "checksum mismatch (the file is damaged)");
  std::string version = good;
  version[18] = 7;
  EXPECT_EQ(reading(version), name + "format version 7, this build reads 1");
  EXPECT_EQ(reading("dspbench snapshot\n12"), name + "truncated inside its header (20 bytes)");
  EXPECT_EQ(reading("# dspbench cell v1\n"), name + "not a dspbench snapshot");
  std::filesystem::remove(path);
  EXPECT_EQ(error_text([&] { read_snapshot(path); }), name + "cannot be read: No such file or directory");
}

}  // namespace
}  // namespace dspbench
