#include <gtest/gtest.h>

#include "core/error.hpp"
#include "envs/env.hpp"

namespace dspbench {
namespace {

TEST(Registry, ListsNeedleReach) {
  const auto& registry = task_registry();
  ASSERT_FALSE(registry.empty());
  EXPECT_EQ(registry.front().name, "NeedleReach");
  auto env = make_env("NeedleReach");
  ASSERT_NE(env, nullptr);
  EXPECT_EQ(env->spec().name, "NeedleReach");
  EXPECT_EQ(task_spec("NeedleReach").act_dim, 5);
  EXPECT_EQ(&task_spec("NeedleReach"), &task_spec("NeedleReach"));
}

TEST(Registry, UnknownTaskSuggestsNearest) {
  std::string known;
  for (const TaskEntry& e : task_registry()) known += (known.empty() ? "" : ", ") + e.name;
  try {
    make_env("NeedleReech");
    FAIL() << "no error for an unknown task";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "unknown task 'NeedleReech'; did you mean 'NeedleReach'? (known: " + known + ")");
  }
  EXPECT_THROW(task_spec("PegTransfr"), Error);
}

}  // namespace
}  // namespace dspbench
