#pragma once
// The one way the programs of this project read their command lines (issue 17): CLI11, with
// house rules that every program shares.
//
// - A flag given twice is refused, "--mu: given more than once", whatever its spellings
//   (`--dump-format` and `--dump_format` are one flag). Only options declared as lists (CLI11's
//   MultiOptionPolicy::TakeAll, such as dilatancy-bench's --mu) gather every occurrence.
// - An unknown flag, a stray argument, an unknown command, a missing value or a missing
//   required flag is a UsageError naming it; a bad value is refused by the option's check
//   (flag_values.hpp) with a message naming the flag and what it accepts.
// - `--flag=` gives the flag the empty value, as `--flag ""` does, for its check to judge (CLI11
//   alone would read it as a missing value); a flag that takes no value refuses `--flag=X`.
// - --help, and the program's other answering flags (--version), answer whatever else is on
//   the line: nothing else is checked then.
// - The help is generated from the declarations: each flag under its first name (aliases such
//   as the '_' spellings are left out), descriptions wrapped, defaults and ranges shown.
//
// Every program maps a UsageError, and a bad value, to exit code 2.
#include <initializer_list>
#include <string>

#include <CLI/CLI.hpp>

#include "usage_error.hpp"

namespace dilatancy::command_line {

// Gives `app` the house rules and help format, before any option is declared (subcommands
// added later inherit them). `usage` is the help's synopsis, one line per form; empty: CLI11's.
void configure(CLI::App& app, const std::string& usage = "");

// The help format and synopsis for a subcommand (`configure` set the rules it inherits).
void set_usage(CLI::App& app, const std::string& usage);

struct Parsed {
  // --help or an answering flag was given: the caller answers (exit 0) and nothing else on the
  // line was checked (the options' variables may be unset; ask the flags' count()).
  bool answered = false;
  bool help = false;      // --help was given, on the program or on a command
  std::string help_text;  // then: the help of the command it was given to
};

// Reads the line into `app`'s options. Throws UsageError, whose message names the flag, the
// argument or the command at fault.
Parsed parse(CLI::App& app, int argc, const char* const* argv,
             std::initializer_list<const CLI::Option*> answering = {});

// "--pressure" for "pressure", and "--dump-every,--dump_every" for "dump-every": a CLI11 name
// list that accepts '-' and '_' alike, spelled first as given (the name help and messages use).
std::string both_spellings(const std::string& name);

}  // namespace dilatancy::command_line
