// What the three programs share on their command lines: the message for a mistyped subcommand
// (common/unknown_command.h), the server's address (common/server_address.h) and the number checks
// (common/command_line.h).
#include <gtest/gtest.h>

#include "common/command_line.h"
#include "common/server_address.h"
#include "common/unknown_command.h"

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

TEST(ServerAddress, AHostAloneGetsTheServersDefaultPort) {
  EXPECT_EQ(address_with_port("127.0.0.1"), "127.0.0.1:50051");
  EXPECT_EQ(address_with_port("login1.example.org"), "login1.example.org:50051");
  EXPECT_EQ(address_with_port("[::1]"), "[::1]:50051");
  EXPECT_EQ(kDefaultServerAddress, "127.0.0.1:" + std::to_string(kDefaultServerPort));
}

TEST(ServerAddress, AnAddressWithAPortOrAUnixSocketIsKept) {
  EXPECT_EQ(address_with_port("127.0.0.1:7000"), "127.0.0.1:7000");
  EXPECT_EQ(address_with_port("[::1]:7000"), "[::1]:7000");
  EXPECT_EQ(address_with_port("unix:/run/pipeflow.sock"), "unix:/run/pipeflow.sock");
  EXPECT_EQ(address_with_port("127.0.0.1:0", PortZero::allowed), "127.0.0.1:0");  // listen: a free port
}

// The message of the refusal of `given`, or "" when it is taken.
std::string refusal(const std::string& given, PortZero port_zero = PortZero::refused) {
  try {
    address_with_port(given, port_zero);
    return "";
  } catch (const ServerAddressError& e) {
    return e.what();
  }
}

TEST(ServerAddress, SchemesAndMalformedAddressesAreRefusedSayingWhatToWrite) {
  EXPECT_EQ(refusal("http://127.0.0.1:50051"),
            "'http://127.0.0.1:50051' has a scheme (http://): give HOST:PORT alone (e.g. 127.0.0.1:50051); the "
            "programs speak gRPC, with TLS by --tls-ca");
  EXPECT_NE(refusal("grpc://host").find("has a scheme (grpc://)"), std::string::npos);
  EXPECT_NE(refusal("127.0.0.1:0").find("the port must be a number from 1 to 65535"), std::string::npos);
  EXPECT_NE(refusal("127.0.0.1:65536", PortZero::allowed).find("from 0 to 65535"), std::string::npos);
  for (const std::string bad : {"host:", "host:http", "host:-1", "host:123456"})
    EXPECT_NE(refusal(bad).find("the port must be a number"), std::string::npos) << bad;
  EXPECT_NE(refusal(":50051").find("names no host"), std::string::npos);
  EXPECT_NE(refusal("::1").find("in brackets"), std::string::npos);
  EXPECT_NE(refusal("[::1").find("[ADDRESS]:PORT"), std::string::npos);
  EXPECT_NE(refusal("[::1]50051").find("[ADDRESS]:PORT"), std::string::npos);
  EXPECT_NE(refusal("").find("is not an address"), std::string::npos);
  EXPECT_NE(refusal("host name").find("is not an address"), std::string::npos);
}

// The refusal as a user sees it: one short line, not CLI11's range up to the largest double.
std::string refusal(const CLI::Validator& check, const std::string& value) {
  CLI::App app;
  double number = 0;
  app.add_option("--wait", number)->check(check);
  try {
    app.parse(std::vector<std::string>{value, "--wait"});  // CLI11 takes the arguments reversed
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return {};
}

TEST(NumberCheck, RefusalsSayWhatIsAllowedInAFewWords) {
  EXPECT_EQ(refusal(kNonNegativeNumber, "-1"), "--wait: -1 is below 0");
  EXPECT_EQ(refusal(kPositiveNumber, "0"), "--wait: 0 is not above 0");
  EXPECT_EQ(refusal(kPositiveNumber, "soon"), "--wait: 'soon' is not a number");
  EXPECT_EQ(refusal(kNonNegativeNumber, "0"), "");
  EXPECT_EQ(refusal(kPositiveNumber, "2.5"), "");
}

}  // namespace
}  // namespace pipeflow
