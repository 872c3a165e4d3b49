// The house rules every program's command line follows (command_line/command_line.hpp), on a
// small CLI11 app: a flag given twice is refused under any of its spellings, lists gather, the
// leftovers and missing pieces are named, `--flag=` is an empty value, --help answers whatever
// else is on the line; and the value checks (flag_values.hpp) are strict and name the range.
#include <cstdlib>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "command_line.hpp"
#include "flag_values.hpp"

namespace cl = dilatancy::command_line;

namespace {

// A program with one of each kind of flag, and a line to read.
struct Program {
  CLI::App app{"A test program.", "prog"};
  double seconds = 30;
  long long every = 0;
  std::string name;
  std::optional<std::string> file;
  std::vector<std::string> list;
  bool quiet = false;
  const CLI::Option* version = nullptr;

  Program() {
    cl::configure(app, "prog [--seconds S] ...");
    cl::add_number(app, "--seconds", seconds, {.min = 0, .max = 86400, .min_exclusive = true, .what = "a number of seconds"},
                   "how long");
    cl::add_number(app, cl::both_spellings("dump-every"), every, {.min = 1, .max = 1e12, .integer = true}, "how often")
        ->default_str("");
    app.add_option("--name", name, "a name")->check(cl::not_empty());
    app.add_option_function<std::string>("--file", [this](const std::string& f) { file = f; }, "a file")
        ->check(cl::file_name());
    app.add_option("--item", list, "an item; repeat for more")
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_flag("--quiet", quiet, "no progress");
    version = app.add_flag("--version")->description("the version");
  }

  cl::Parsed parse(std::vector<std::string> args) {
    args.insert(args.begin(), "prog");
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    return cl::parse(app, static_cast<int>(argv.size()), argv.data(), {version});
  }
};

// The UsageError's message for `args`, or "" when the line is accepted.
std::string refusal(std::vector<std::string> args) {
  Program p;
  try {
    p.parse(std::move(args));
  } catch (const cl::UsageError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CommandLine, ReadsValuesInEitherForm) {
  Program p;
  p.parse({"--seconds", "2.5", "--dump_every=10", "--name=x", "--file", "f.json", "--quiet"});
  EXPECT_EQ(p.seconds, 2.5);
  EXPECT_EQ(p.every, 10);
  EXPECT_EQ(p.name, "x");
  EXPECT_EQ(p.file, "f.json");
  EXPECT_TRUE(p.quiet);
}

TEST(CommandLine, DefaultsStayWhenAbsent) {
  Program p;
  p.parse({});
  EXPECT_EQ(p.seconds, 30);
  EXPECT_EQ(p.every, 0);
  EXPECT_FALSE(p.file);
  EXPECT_FALSE(p.quiet);
}

TEST(CommandLine, RefusesAFlagGivenTwice) {
  EXPECT_EQ(refusal({"--seconds", "1", "--seconds", "2"}), "--seconds: given more than once");
  EXPECT_EQ(refusal({"--quiet", "--quiet"}), "--quiet: given more than once");
  EXPECT_EQ(refusal({"--file", "a", "--file=b"}), "--file: given more than once");
  // One flag under both spellings is still one flag; it is named by its first.
  EXPECT_EQ(refusal({"--dump-every", "1", "--dump_every", "2"}), "--dump-every: given more than once");
  // The repeat is the fault named, even when one of the values is bad too.
  EXPECT_EQ(refusal({"--seconds", "x", "--seconds", "2"}), "--seconds: given more than once");
}

TEST(CommandLine, ListsGatherEveryOccurrence) {
  Program p;
  p.parse({"--item", "a", "--item", "b"});
  EXPECT_EQ(p.list, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(refusal({"--item", "a", "b"}), "unexpected argument 'b'; see --help");
}

TEST(CommandLine, NamesWhatIsLeftOver) {
  EXPECT_EQ(refusal({"--bogus", "1"}), "unknown flag --bogus; see --help");
  EXPECT_EQ(refusal({"--bogus=1"}), "unknown flag --bogus; see --help");
  EXPECT_EQ(refusal({"-x"}), "unknown flag -x; see --help");
  EXPECT_EQ(refusal({"stray"}), "unexpected argument 'stray'; see --help");
  EXPECT_EQ(refusal({"--seconds", "1", "2"}), "unexpected argument '2'; see --help");
  // No prefix matching: an abbreviation is an unknown flag.
  EXPECT_EQ(refusal({"--sec", "1"}), "unknown flag --sec; see --help");
}

TEST(CommandLine, NamesAMissingValue) {
  EXPECT_EQ(refusal({"--seconds"}), "--seconds: needs a value");
  EXPECT_EQ(refusal({"--quiet", "--name"}), "--name: needs a value");
}

TEST(CommandLine, AnEmptyInlineValueIsAnEmptyValue) {
  EXPECT_EQ(refusal({"--name="}), "--name: must not be empty");
  EXPECT_EQ(refusal({"--name", ""}), "--name: must not be empty");
  EXPECT_EQ(refusal({"--seconds="}), "--seconds: must be a number of seconds in (0, 86400], got ''");
}

TEST(CommandLine, AToggleTakesNoValue) {
  EXPECT_EQ(refusal({"--quiet=1"}), "--quiet: takes no value");
  EXPECT_EQ(refusal({"--quiet="}), "--quiet: takes no value");
}

TEST(CommandLine, AFileFlagRefusesAForgottenName) {
  // CLI11 takes the next argument as the value, even a flag: a forgotten file name.
  EXPECT_EQ(refusal({"--file", "--quiet"}), "--file: needs a file name, got '--quiet'");
  EXPECT_EQ(refusal({"--file="}), "--file: needs a file name, got ''");
}

TEST(CommandLine, HelpAndAnsweringFlagsAnswerWhateverElseIsOnTheLine) {
  Program p;
  const cl::Parsed help = p.parse({"--bogus", "--seconds", "x", "--help"});
  EXPECT_TRUE(help.answered);
  EXPECT_TRUE(help.help);
  EXPECT_NE(help.help_text.find("Usage: prog [--seconds S] ..."), std::string::npos) << help.help_text;
  Program r;
  EXPECT_TRUE(r.parse({"--quiet=1", "--help"}).help);
  Program q;
  const cl::Parsed version = q.parse({"--seconds", "0", "--version"});
  EXPECT_TRUE(version.answered);
  EXPECT_FALSE(version.help);
  EXPECT_EQ(q.version->count(), 1u);
}

TEST(CommandLine, HelpListsEachFlagOnceUnderItsFirstNameWithDefaultsAndRanges) {
  Program p;
  const std::string text = p.parse({"-h"}).help_text;
  EXPECT_NE(text.find("--dump-every N "), std::string::npos) << text;
  EXPECT_EQ(text.find("--dump_every"), std::string::npos) << text;
  EXPECT_NE(text.find("--seconds X=30"), std::string::npos) << text;
  EXPECT_NE(text.find("how long; in (0, 86400]"), std::string::npos) << text;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) EXPECT_LE(line.size(), 92u) << line;
}

TEST(CommandLine, NamesAMissingRequiredFlagOrCommand) {
  CLI::App app{"", "prog"};
  cl::configure(app);
  app.require_subcommand(1);
  std::string server, id;
  CLI::App* submit = app.add_subcommand("submit", "submit");
  submit->add_option("--server", server)->required();
  CLI::App* status = app.add_subcommand("status", "status");
  status->add_option("ID", id)->required();
  app.add_subcommand("help", "hidden")->group("");
  const auto refused = [&app](std::vector<const char*> argv) -> std::string {
    argv.insert(argv.begin(), "prog");
    try {
      cl::parse(app, static_cast<int>(argv.size()), argv.data());
    } catch (const cl::UsageError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refused({}), "a command is required: submit or status; see --help");
  EXPECT_EQ(refused({"launch"}), "unknown command 'launch'; known: submit, status");
  EXPECT_EQ(refused({"submit"}), "--server: required; see --help");
  EXPECT_EQ(refused({"submit", "--bogus"}), "unknown flag --bogus; see --help");
  EXPECT_EQ(refused({"status"}), "ID: required; see --help");
  EXPECT_EQ(refused({"submit", "--server", "a", "--server", "b"}), "--server: given more than once");
  EXPECT_EQ(refused({"status", "7"}), "");
  EXPECT_EQ(id, "7");
}

TEST(CommandLine, EnvironmentFallbackFillsAnAbsentFlagOnly) {
  ::setenv("DILATANCY_TEST_TOKEN", "from-env", 1);
  for (const bool given : {false, true}) {
    CLI::App app{"", "prog"};
    cl::configure(app);
    std::string token;
    app.add_option("--token", token)->envname("DILATANCY_TEST_TOKEN");
    std::vector<const char*> argv{"prog"};
    if (given) argv.insert(argv.end(), {"--token", "from-line"});
    cl::parse(app, static_cast<int>(argv.size()), argv.data());
    EXPECT_EQ(token, given ? "from-line" : "from-env");
  }
  ::unsetenv("DILATANCY_TEST_TOKEN");
}

TEST(CommandLine, BothSpellings) {
  EXPECT_EQ(cl::both_spellings("pressure"), "--pressure");
  EXPECT_EQ(cl::both_spellings("dump-every"), "--dump-every,--dump_every");
  EXPECT_EQ(cl::both_spellings("transient_cycles"), "--transient_cycles,--transient-cycles");
}

TEST(FlagValues, NumbersAreReadWholeAndStrictly) {
  EXPECT_EQ(cl::parse_finite_number("2e-3"), 2e-3);
  EXPECT_EQ(cl::parse_finite_number("-4"), -4);
  EXPECT_EQ(cl::parse_finite_number("0.1"), 0.1);  // the nearest double, as a literal
  for (const char* bad : {"", " 1", "1 ", "nan", "NaN", "inf", "-inf", "1e400", "0x10", "1e5x", "2e-3,4e-3", "+"})
    EXPECT_FALSE(cl::parse_finite_number(bad)) << bad;
}

TEST(FlagValues, RangesAreWrittenShortAndExact) {
  EXPECT_EQ(cl::format_number(86400), "86400");
  EXPECT_EQ(cl::format_number(1e9), "1e9");
  EXPECT_EQ(cl::format_number(1e12), "1e12");
  EXPECT_EQ(cl::format_number(366 * 86400.0), "3.16224e7");
  EXPECT_EQ(cl::format_number(1e-7), "1e-7");
  EXPECT_EQ(cl::format_number(0.002), "0.002");
  EXPECT_EQ(cl::format_number(-5), "-5");
  EXPECT_EQ(cl::format_range({.min = 0, .max = 1e9, .min_exclusive = true}), "(0, 1e9]");
  EXPECT_EQ(cl::format_range({.min = 1, .max = 65535, .integer = true}), "[1, 65535]");
}

TEST(FlagValues, OutOfRangeIsRefusedWithTheRangeNeverClamped) {
  EXPECT_EQ(refusal({"--seconds", "0"}), "--seconds: must be a number of seconds in (0, 86400], got '0'");
  EXPECT_EQ(refusal({"--seconds", "86401"}), "--seconds: must be a number of seconds in (0, 86400], got '86401'");
  EXPECT_EQ(refusal({"--seconds", "nan"}), "--seconds: must be a number of seconds in (0, 86400], got 'nan'");
  EXPECT_EQ(refusal({"--dump-every", "2.5"}), "--dump-every: must be an integer in [1, 1e12], got '2.5'");
  EXPECT_EQ(refusal({"--dump-every", "1e13"}), "--dump-every: must be an integer in [1, 1e12], got '1e13'");
  EXPECT_EQ(refusal({"--seconds", "86400", "--dump-every", "1e12"}), "");
}
