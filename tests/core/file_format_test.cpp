// What every written file says about itself (a header line, or a sidecar for a CSV), and the
// checks on reading it back.
#include "core/file_format.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "core/atomic_file.hpp"
#include "core/dataset_file.hpp"
#include "core/error.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "dspbench_file_format";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(FileFormat, HeaderStyleFollowsTheExtension) {
  EXPECT_EQ(file_format::seal("results", "a,b\n1,2\n", "x.csv").substr(0, 28), "# dspbench results v1 fnv1a6");
  EXPECT_EQ(file_format::seal("table", "x", "t.tex").substr(0, 20), "% dspbench table v1 ");
  const std::string html = file_format::seal("report", "<!DOCTYPE html>\n", "r.html");
  EXPECT_EQ(html.substr(0, 25), "<!-- dspbench report v1 f");
  EXPECT_NE(html.find(" -->\n<!DOCTYPE html>"), std::string::npos) << html;
  EXPECT_EQ(file_format::unseal(html, "r.html", "report"), "<!DOCTYPE html>\n");
  EXPECT_THROW(file_format::seal("nonsense", "x", "x.csv"), Error);
}

TEST(FileFormat, RoundTripAndEveryDamageIsNamed) {
  const std::string path = temp_path("r.dat");  // a format with comments: the record is line 1
  const std::string body = "task,score\nNeedleReach,0.5\n";
  file_format::write_sealed(path, "results", body);
  int version = 0;
  EXPECT_EQ(file_format::read_sealed(path, "results", &version), body);
  EXPECT_EQ(version, 1);
  const std::string text = read_file(path);

  auto fails = [&](const std::string& content, const std::string& kind, const std::string& expected) {
    write_file_atomically(path, content);
    const std::string message = testing::error_text([&] { file_format::read_sealed(path, kind); });
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  };
  fails("", "results", "is empty");
  fails(text.substr(0, 10), "results", "truncated");
  fails(text.substr(0, text.size() - 5), "results", "truncated or corrupt: checksum");
  std::string flipped = text;
  flipped[flipped.find("0.5")] = '7';
  fails(flipped, "results", "truncated or corrupt");
  fails(text + "extra\n", "results", "truncated or corrupt");
  fails(body, "results", "has no dspbench header line");
  fails(file_format::seal("dataset", body, path), "results", "is a dspbench dataset file, expected results");
  std::string newer = text;
  newer.replace(newer.find(" v1 "), 4, " v2 ");
  fails(newer, "results", "results format v2, written by a newer dspbench; this build reads up to v1");
  std::string unknown = text;
  unknown.replace(unknown.find("results"), 7, "weights");
  fails(unknown, "", "unknown kind 'weights'");
  fails("# dspbench results v1 fnv1a64=xyz\n", "results", "malformed checksum");
  fails("# dspbench results version1 fnv1a64=0000000000000000\n", "results", "malformed format version");
  EXPECT_NE(testing::error_text([&] { file_format::read_sealed(temp_path("missing.csv"), "results"); }).find("no such file"),
            std::string::npos);
  EXPECT_NE(testing::error_text([&] { file_format::read_sealed(std::filesystem::temp_directory_path().string(), "results"); })
                .find("is a directory"),
            std::string::npos);
}

TEST(FileFormat, CsvIsPlainWithItsRecordInASidecar) {
  const std::string path = temp_path("plain.csv");
  const std::string side = path + ".meta.json";
  const std::string body = "task,score\nNeedleReach,0.5\n";
  std::filesystem::remove(side);
  file_format::write_sealed(path, "results", body);
  EXPECT_EQ(read_file(path), body);  // byte for byte: line 1 is the CSV header
  EXPECT_EQ(file_format::sidecar_path(path), side);
  const std::string sidecar = read_file(side);
  EXPECT_EQ(sidecar, file_format::sidecar_text("results", body));
  for (const char* field : {"\"format\": \"dspbench\"", "\"kind\": \"results\"", "\"version\": 1", "\"bytes\": 27"})
    EXPECT_NE(sidecar.find(field), std::string::npos) << field << " in " << sidecar;
  const file_format::Contents back = file_format::read_checked(path, "results");
  EXPECT_EQ(back.body, body);
  EXPECT_EQ(back.version, 1);
  EXPECT_EQ(back.header_lines, 0);
  EXPECT_FALSE(file_format::is_newer_format(body, path, "results"));

  auto fails = [&](const std::string& content, const std::string& sidecar_content, const std::string& kind,
                   const std::string& expected) {
    write_file_atomically(path, content);
    write_file_atomically(side, sidecar_content);
    const std::string message = testing::error_text([&] { file_format::read_sealed(path, kind); });
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  };
  fails(body.substr(0, 20), sidecar, "results", "is truncated or changed: it has 20 bytes, its sidecar '" + side + "' records 27");
  fails(body + "x\n", sidecar, "results", "it has 29 bytes");
  std::string flipped = body;
  flipped[flipped.find("0.5")] = '7';
  fails(flipped, sidecar, "results", "is corrupt or changed: checksum");
  fails(body, file_format::sidecar_text("artefact", body), "results", "is a dspbench artefact file, expected results");
  std::string newer = sidecar;
  newer.replace(newer.find("\"version\": 1"), 12, "\"version\": 2");
  fails(body, newer, "results", "results format v2, written by a newer dspbench; this build reads up to v1");
  EXPECT_TRUE(file_format::is_newer_format(body, path, "results"));
  std::string unknown = sidecar;
  unknown.replace(unknown.find("\"results\""), 9, "\"weights\"");
  fails(body, unknown, "", "unknown kind 'weights'");
  fails(body, "{\"format\": \"dspbench\"", "results", "is not a JSON object");
  std::string no_digest = sidecar;
  no_digest.replace(no_digest.find("fnv1a64"), 7, "fnv1a32");
  fails(body, no_digest, "results", "has no valid 'fnv1a64'");
  EXPECT_FALSE(file_format::is_newer_format(body, path, "results"));  // damaged is not newer
  std::filesystem::remove(side);
  EXPECT_NE(testing::error_text([&] { file_format::read_sealed(path, "results"); })
                .find("'" + path + "' has no dspbench sidecar '" + side + "' and no header line"),
            std::string::npos);
}

TEST(FileFormat, CsvFilesSealedInLineBeforeSidecarsStillRead) {
  const std::string path = temp_path("older.csv");
  std::filesystem::remove(path + ".meta.json");
  const std::string body = "task,score\nNeedleReach,0.5\n";
  write_file_atomically(path, file_format::seal("results", body, path));
  const file_format::Contents back = file_format::read_checked(path, "results");
  EXPECT_EQ(back.body, body);
  EXPECT_EQ(back.header_lines, 1);
  std::string newer = read_file(path);
  newer.replace(newer.find(" v1 "), 4, " v2 ");
  EXPECT_TRUE(file_format::is_newer_format(newer, path, "results"));
  EXPECT_FALSE(file_format::is_newer_format(newer, path, "cell"));
}

TEST(FileFormat, UserInputsNeedNoHeaderButAreCheckedWhenTheyHaveOne) {
  int lines = -1;
  EXPECT_EQ(file_format::unseal_input("method,task\n", "s.csv", &lines), "method,task\n");
  EXPECT_EQ(lines, 0);
  const std::string sealed = file_format::seal("results", "method,task\n", "s.csv");
  EXPECT_EQ(file_format::unseal_input(sealed, "s.csv", &lines), "method,task\n");
  EXPECT_EQ(lines, 1);
  EXPECT_THROW(file_format::unseal_input(sealed.substr(0, sealed.size() - 2), "s.csv"), Error);
  EXPECT_NE(testing::error_text([] { file_format::unseal_input(" \n", "s.csv"); }).find("'s.csv' is empty"), std::string::npos);
  // A comment that merely starts with '#' is a user's, not ours.
  EXPECT_EQ(file_format::unseal_input("# my notes\n1\n", "e.txt"), "# my notes\n1\n");
  // A CSV the suite wrote is checked by its sidecar when it is given as input.
  const std::string path = temp_path("scores.csv");
  file_format::write_sealed(path, "results", "method,task\nbc,NeedleReach\n");
  EXPECT_EQ(file_format::read_input(path, &lines), "method,task\nbc,NeedleReach\n");
  EXPECT_EQ(lines, 0);
  write_file_atomically(path, "method,task\nbc,NeedlePick\n");
  EXPECT_NE(testing::error_text([&] { file_format::read_input(path); }).find("is truncated or changed"), std::string::npos);
}

Dataset small_set(int episodes, bool perturbed) {
  Dataset d;
  const int rows = episodes * 3;
  d.inputs.resize(rows, 2);
  d.actions.resize(rows, 1);
  for (int i = 0; i < rows; ++i) {
    d.inputs(i, 0) = 0.1f * i;
    d.inputs(i, 1) = 1.0f / 3.0f + i;
    d.actions(i, 0) = -0.7f * i;
    d.perturbed.push_back(perturbed && i % 2);
    d.from_perturbed.push_back(perturbed);
    d.episode.push_back(i / 3);
  }
  d.episodes = episodes;
  return d;
}

TEST(DatasetFile, RoundTripsBitIdenticalAndRefusesMoreEpisodesThanItHolds) {
  DatasetFile file;
  file.task = "NeedleReach";
  file.noise = "gaussian";
  file.seed = 3;
  file.clean_attempts = 5;
  file.perturbed_success_rate = 0.5;
  file.clean = small_set(2, false);
  file.perturbed = small_set(3, true);
  const std::string path = temp_path("d.dataset");
  write_dataset_file(path, file);
  const DatasetFile back = read_dataset_file(path);
  EXPECT_EQ(back.task, "NeedleReach");
  EXPECT_EQ(back.noise, "gaussian");
  EXPECT_EQ(back.seed, 3u);
  EXPECT_EQ(back.clean.inputs, file.clean.inputs);
  EXPECT_EQ(back.perturbed.actions, file.perturbed.actions);
  EXPECT_EQ(back.perturbed.perturbed, file.perturbed.perturbed);
  EXPECT_EQ(back.perturbed.from_perturbed, file.perturbed.from_perturbed);
  EXPECT_EQ(back.perturbed.episodes, 3);
  const Dataset first = first_episodes(back.perturbed, 2, "--perturbed", path);
  EXPECT_EQ(first.size(), 6);
  EXPECT_EQ(first.episodes, 2);
  EXPECT_NE(testing::error_text([&] { first_episodes(back.clean, 3, "--clean", path); })
                .find("--clean 3 asks more episodes than dataset '" + path + "' holds (2)"),
            std::string::npos);
  // Damage is named; content errors carry the line.
  const std::string text = read_file(path);
  write_file_atomically(path, text.substr(0, text.size() / 2));
  EXPECT_NE(testing::error_text([&] { read_dataset_file(path); }).find("truncated or corrupt"), std::string::npos);
  std::string body = dataset_file_body(file);
  body.replace(body.find("clean,1,0,"), 10, "clean,7,0,");
  write_file_atomically(path, file_format::seal("dataset", body, path));
  EXPECT_NE(testing::error_text([&] { read_dataset_file(path); }).find(path + ":"), std::string::npos);
}

TEST(DatasetFile, PerEpisodeStatisticsRoundTripAndMustAddUp) {
  DatasetFile file;
  file.task = "NeedleReach";
  file.noise = "gaussian";
  file.clean_attempts = 5;
  file.perturbed_success_rate = 1.0 / 3.0;
  file.non_finite_episodes = 1;
  file.clean_attempt_ends = {2, 5};
  file.perturbed_final_success = {0, 1, 0};
  file.clean = small_set(2, false);
  file.perturbed = small_set(3, true);
  const std::string path = temp_path("stats.dataset");
  write_dataset_file(path, file);
  const DatasetFile back = read_dataset_file(path);
  EXPECT_EQ(back.non_finite_episodes, 1);
  EXPECT_EQ(back.clean_attempt_ends, file.clean_attempt_ends);
  EXPECT_EQ(back.perturbed_final_success, file.perturbed_final_success);
  EXPECT_EQ(back.digest.size(), 16u);
  EXPECT_NE(read_file(path).find("fnv1a64=" + back.digest), std::string::npos);

  // A file written before the per-episode lines existed still reads; they are just unknown.
  std::string body = dataset_file_body(file);
  for (const char* key : {"# non_finite_episodes=", "# clean_attempt_ends=", "# perturbed_final_success="}) {
    const size_t at = body.find(key);
    body.erase(at, body.find('\n', at) + 1 - at);
  }
  write_file_atomically(path, file_format::seal("dataset", body, path));
  const DatasetFile older = read_dataset_file(path);
  EXPECT_EQ(older.non_finite_episodes, -1);
  EXPECT_TRUE(older.clean_attempt_ends.empty());
  EXPECT_TRUE(older.perturbed_final_success.empty());
  EXPECT_EQ(older.clean.inputs, file.clean.inputs);

  // Present, they must agree with the episode counts and the totals.
  auto error_with = [&](const std::string& from, const std::string& to) {
    std::string changed = dataset_file_body(file);
    changed.replace(changed.find(from), from.size(), to);
    write_file_atomically(path, file_format::seal("dataset", changed, path));
    return testing::error_text([&] { read_dataset_file(path); });
  };
  EXPECT_NE(error_with("clean_attempt_ends=2,5", "clean_attempt_ends=2").find(
                "dataset '" + path + "': clean_attempt_ends has 1 entries for 2 clean episodes"),
            std::string::npos);
  EXPECT_NE(error_with("clean_attempt_ends=2,5", "clean_attempt_ends=2,6").find(
                "clean_attempt_ends entry '6' does not rise from 2 and stay within clean_attempts 5"),
            std::string::npos);
  EXPECT_NE(error_with("perturbed_final_success=0,1,0", "perturbed_final_success=1,1,0").find(
                "perturbed_final_success has 2 of 3 successful, but perturbed_success_rate is 0.3333333333333333"),
            std::string::npos);
  EXPECT_NE(error_with("perturbed_final_success=0,1,0", "perturbed_final_success=0,2,0").find(
                "perturbed_final_success entry '2' is not 0 or 1"),
            std::string::npos);
}

}  // namespace
}  // namespace dspbench
