// The message for a mistyped subcommand, which the three programs print (common/unknown_command.h).
#include "common/unknown_command.h"

#include <gtest/gtest.h>

namespace pipeflow {
namespace {

const std::vector<std::string> kCommands{"submit", "sweep", "jobs", "show", "cancel", "retry", "get",
                                         "study",  "plot",  "tradeoff", "watch"};

TEST(UnknownCommand, EditDistanceCountsASwapOfNeighboursAsOneEdit) {
  EXPECT_EQ(edit_distance("submit", "submit"), 0u);
  EXPECT_EQ(edit_distance("sumbit", "submit"), 1u);  // m and b swapped
  EXPECT_EQ(edit_distance("watc", "watch"), 1u);
  EXPECT_EQ(edit_distance("submitt", "submit"), 1u);
  EXPECT_EQ(edit_distance("shw", "show"), 1u);
  EXPECT_EQ(edit_distance("", "get"), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(UnknownCommand, SuggestsTheNearestCommand) {
  EXPECT_EQ(unknown_command_message("sumbit", kCommands), "unknown command 'sumbit'; did you mean 'submit'?");
  EXPECT_EQ(unknown_command_message("jbos", kCommands), "unknown command 'jbos'; did you mean 'jobs'?");
  EXPECT_EQ(unknown_command_message("tradeof", kCommands), "unknown command 'tradeof'; did you mean 'tradeoff'?");
  EXPECT_EQ(unknown_command_message("rn", {"run", "serve", "xdmf"}), "unknown command 'rn'; did you mean 'run'?");
}

TEST(UnknownCommand, ListsTheCommandsWhenNoneIsNear) {
  EXPECT_EQ(unknown_command_message("xyzzy", {"run", "serve", "xdmf"}),
            "unknown command 'xyzzy'; the commands are run, serve, xdmf");
}

}  // namespace
}  // namespace pipeflow
